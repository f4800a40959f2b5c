"""One run per work_dir: an OS lock (``fcntl.flock``) on ``WORK_DIR/run.lock``.

A run's knowledge base node takes the lock at its start and holds it, an open file, for
the run's life; the kernel releases it when that process ends, however it ends, so a
lock left by a run that died is taken over by the next one (the pid in the file is only
what an error names, never what decides). ``prepare_world`` checks it before it writes
anything, so a second ``farm.launch`` on a busy work_dir is refused before any node
starts and the first run's store, problem and plan files are neither moved nor shared.
"""
from __future__ import annotations

import errno
import fcntl
import os
import time
from pathlib import Path
from typing import Optional

from farmbot_rosplan.errors import InputError

LOCK_NAME = "run.lock"


class RunLockHeld(InputError):
    """The work_dir is in use by another run: str() names the work_dir and the holder's pid."""

    def __init__(self, work_dir: Path, holder: str):
        super().__init__(f"work_dir {work_dir} is in use by another run ({holder}); "
                         f"wait for it to end, stop it, or give this run another work_dir:=", None)
        self.work_dir = work_dir
        self.holder = holder


def _holder(fd: int) -> str:
    """What the lock file says of its holder: ``pid N since T (what)``."""
    try:
        text = os.pread(fd, 512, 0).decode("utf-8", "replace").strip()
    except OSError:
        text = ""
    return text or "a process that has not written its pid yet"


class RunLock:
    """``RunLock(work_dir).acquire()`` holds the work_dir's lock until ``release()`` or the
    process's end; raises RunLockHeld when a live process holds it. The file descriptor is
    not inherited by children (Python's default), so a planner left running does not hold it."""

    def __init__(self, work_dir, what: str = ""):
        self.work_dir = Path(work_dir)
        self.path = self.work_dir / LOCK_NAME
        self.what = what
        self._fd: Optional[int] = None

    def acquire(self) -> "RunLock":
        self.work_dir.mkdir(parents=True, exist_ok=True)
        fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as err:
            holder = _holder(fd)
            os.close(fd)
            if err.errno in (errno.EWOULDBLOCK, errno.EAGAIN):
                raise RunLockHeld(self.work_dir, holder) from None
            raise
        # ours now: whatever a dead holder left is replaced by this process's pid
        text = f"pid {os.getpid()} since {time.strftime('%Y-%m-%dT%H:%M:%SZ', time.gmtime())}"
        text += f" ({self.what})\n" if self.what else "\n"
        os.ftruncate(fd, 0)
        os.pwrite(fd, text.encode(), 0)
        os.fsync(fd)
        self._fd = fd
        return self

    @property
    def held(self) -> bool:
        return self._fd is not None

    def release(self) -> None:
        if self._fd is not None:
            os.close(self._fd)      # closing the last descriptor releases the flock
            self._fd = None

    def __enter__(self) -> "RunLock":
        return self.acquire()

    def __exit__(self, *exc) -> None:
        self.release()


def check_free(work_dir) -> None:
    """RunLockHeld when a live run holds ``work_dir``'s lock; nothing when it is free or
    there is none yet. Takes the lock shared for a moment, so checkers do not block each other."""
    path = Path(work_dir) / LOCK_NAME
    try:
        fd = os.open(path, os.O_RDONLY)
    except FileNotFoundError:
        return
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
        except OSError as err:
            if err.errno in (errno.EWOULDBLOCK, errno.EAGAIN):
                raise RunLockHeld(Path(work_dir), _holder(fd)) from None
            raise
    finally:
        os.close(fd)     # also releases the shared lock
