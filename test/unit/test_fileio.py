"""Atomic files (issue 22 item 2): a file is replaced whole or left as it was; a full disk or a
read-only file system is said as what it is."""
import errno
import os

import pytest

from farmbot_rosplan import fileio
from farmbot_rosplan.fileio import FileWriteError, atomic_write_text, describe_os_error


def test_writes_and_replaces_whole(tmp_path):
    path = tmp_path / "report.json"
    atomic_write_text(path, "one")
    atomic_write_text(path, "two")
    assert path.read_text() == "two"
    assert [p.name for p in tmp_path.iterdir()] == ["report.json"]    # no temporary file left


def test_a_full_disk_leaves_the_last_good_file(tmp_path, monkeypatch):
    path = tmp_path / "report.json"
    atomic_write_text(path, '{"good": true}')
    real_fsync = os.fsync

    def full(fd):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
    monkeypatch.setattr(fileio.os, "fsync", full)
    with pytest.raises(FileWriteError) as err:
        atomic_write_text(path, '{"good": false}')
    monkeypatch.setattr(fileio.os, "fsync", real_fsync)
    assert str(err.value) == f"cannot write {path}: disk full ([Errno 28] No space left on device)"
    assert err.value.errno == errno.ENOSPC
    assert path.read_text() == '{"good": true}'
    assert [p.name for p in tmp_path.iterdir()] == ["report.json"]


def test_a_directory_that_cannot_be_written_is_said(tmp_path):
    with pytest.raises(FileWriteError) as err:
        atomic_write_text(tmp_path / "no-such-dir" / "plan.pddl", "x")
    assert "cannot write" in str(err.value) and "No such file or directory" in str(err.value)


@pytest.mark.parametrize("code, words", [(errno.ENOSPC, "disk full"), (errno.EROFS, "read-only file system"),
                                         (errno.EACCES, "permission denied")])
def test_os_errors_are_named(code, words):
    assert describe_os_error(OSError(code, os.strerror(code))).startswith(words + " ([Errno")
