"""One run per work_dir (issue 22 item 1): store/lock.py's flock, held by a live process,
refuses a second run naming the work_dir and the holder's pid; a dead holder's lock is taken over;
fresh_store never moves the farm.db of a live run aside."""
import os
import subprocess
import sys
import textwrap

import pytest

from farmbot_rosplan.store import fresh_store, StoreIdentity
from farmbot_rosplan.store.lock import LOCK_NAME, RunLock, RunLockHeld, check_free


def _holder(work_dir):
    """A child process that takes the lock and waits for a line on stdin."""
    code = textwrap.dedent(f"""
        import sys
        from farmbot_rosplan.store.lock import RunLock
        lock = RunLock({str(work_dir)!r}, what="test holder").acquire()
        print("held", flush=True)
        sys.stdin.readline()
    """)
    proc = subprocess.Popen([sys.executable, "-c", code], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "held"
    return proc


def test_a_second_run_is_refused_naming_the_work_dir_and_the_holders_pid(tmp_path):
    proc = _holder(tmp_path)
    try:
        with pytest.raises(RunLockHeld) as err:
            check_free(tmp_path)
        assert f"work_dir {tmp_path} is in use by another run (pid {proc.pid} since" in str(err.value)
        assert "(test holder)" in str(err.value)
        with pytest.raises(RunLockHeld):
            RunLock(tmp_path).acquire()
    finally:
        proc.stdin.close()
        proc.wait(timeout=10)


def test_a_dead_holders_lock_is_taken_over(tmp_path):
    proc = _holder(tmp_path)
    proc.kill()
    proc.wait(timeout=10)
    assert f"pid {proc.pid}" in (tmp_path / LOCK_NAME).read_text()   # its pid is still written there
    check_free(tmp_path)
    with RunLock(tmp_path, what="next") as lock:
        assert lock.held
        assert (tmp_path / LOCK_NAME).read_text().startswith(f"pid {os.getpid()} since")
    assert not lock.held
    check_free(tmp_path)        # released


def test_no_lock_file_is_free(tmp_path):
    check_free(tmp_path / "nothing-here")


def test_fresh_store_does_not_move_a_live_runs_store_aside(tmp_path):
    db = tmp_path / "farm.db"
    fresh_store(db, StoreIdentity("g")).close()
    proc = _holder(tmp_path)
    try:
        with pytest.raises(RunLockHeld):
            fresh_store(db, StoreIdentity("other"))
        assert db.is_file() and not (tmp_path / "farm.db.old").exists()
    finally:
        proc.stdin.close()
        proc.wait(timeout=10)
    fresh_store(db, StoreIdentity("other")).close()      # the run has ended: a new store, the old kept
    assert (tmp_path / "farm.db.old").is_file()


def test_prepare_world_refuses_a_busy_work_dir_before_writing(tmp_path):
    from farmbot_rosplan.cli.prepare_world import main
    proc = _holder(tmp_path)
    try:
        out = tmp_path / "initial-world.pddl"
        assert main(["--what", "problem", "--garden", "small", "-o", str(out)]) == 1
        assert not out.exists()
    finally:
        proc.stdin.close()
        proc.wait(timeout=10)
    assert main(["--what", "problem", "--garden", "small", "-o", str(out)]) == 0
    assert out.is_file()
