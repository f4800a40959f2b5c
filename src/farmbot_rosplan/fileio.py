"""Files written whole or not at all, and I/O errors said as what they are.

``atomic_write_text``/``atomic_write_bytes`` write a temporary file in the target's own
directory, fsync it and ``os.replace`` it over the target: a reader sees the old file or
the new one, never a truncated one, and a full disk leaves the last good file in place
(``Path.write_text`` truncates first: a full disk left report.json at 0 bytes).
"""
from __future__ import annotations

import errno
import os
import tempfile
from pathlib import Path

from farmbot_rosplan.errors import FarmbotRosplanError

#: errno -> what a user reads (the rest: the system's own words)
_WHAT = {errno.ENOSPC: "disk full", errno.EROFS: "read-only file system", errno.EDQUOT: "disk quota exceeded",
         errno.EACCES: "permission denied", errno.EPERM: "operation not permitted", errno.EIO: "I/O error"}


class FileWriteError(FarmbotRosplanError):
    """A file that could not be written: str() is ``cannot write PATH: WHAT ([Errno N] ...)``."""

    def __init__(self, path, err: OSError):
        self.path = str(path)
        self.errno = err.errno
        super().__init__(f"cannot write {path}: {describe_os_error(err)}")


def describe_os_error(err: OSError) -> str:
    """``disk full ([Errno 28] No space left on device)`` for ENOSPC, and so on."""
    what = _WHAT.get(err.errno)
    detail = f"[Errno {err.errno}] {err.strerror}" if err.errno else str(err)
    return f"{what} ({detail})" if what else detail


def atomic_write_bytes(path, data: bytes, mode: int = 0o644) -> Path:
    """``data`` as the whole of ``path``, or FileWriteError and ``path`` as it was."""
    path = Path(path)
    tmp = None
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=str(path.parent))
        try:
            with os.fdopen(fd, "wb") as f:
                f.write(data)
                f.flush()
                os.fsync(f.fileno())
            os.chmod(tmp, mode)
            os.replace(tmp, path)
        except BaseException:
            try:
                os.unlink(tmp)
            except OSError:
                pass
            raise
    except OSError as err:
        raise FileWriteError(path, err) from None
    _fsync_dir(path.parent)
    return path


def atomic_write_text(path, text: str, encoding: str = "utf-8", mode: int = 0o644) -> Path:
    return atomic_write_bytes(path, text.encode(encoding), mode)


def _fsync_dir(directory: Path) -> None:
    """The rename made durable; a directory that cannot be opened (some file systems) is not an error."""
    try:
        fd = os.open(str(directory), os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)
