"""A store that cannot be written is refused at start with the reason (issue 22 item 2): a
read-only farm.db used to pass the start-up check, and the KB and simulator nodes died at
their first save."""
import os
import subprocess

import pytest

from farmbot_rosplan.store import FarmStore, StoreError, StoreIdentity, fresh_store
from testdata import fill, tmpfs


@pytest.fixture
def read_only_dir(tmp_path):
    """A small tmpfs holding a fresh store, then remounted read-only (needs root)."""
    if os.geteuid() != 0:
        pytest.skip("mounting a tmpfs needs root")
    with tmpfs(tmp_path / "ro", "2m") as mnt:
        fresh_store(mnt / "farm.db", StoreIdentity("g")).close()
        subprocess.run(["mount", "-o", "remount,ro", str(mnt)], check=True)
        yield mnt


def test_a_read_only_store_is_refused_at_start(read_only_dir):
    db = read_only_dir / "farm.db"
    with pytest.raises(StoreError, match=f"^{db}: cannot be written: the store is a read-only file system"):
        FarmStore(db, StoreIdentity("g"), check=True)
    with pytest.raises(StoreError, match=f"^{db}: cannot keep the previous state as farm.db.old: "
                                         r"read-only file system \(\[Errno 30\]"):
        fresh_store(db, StoreIdentity("g"))


def test_a_store_sqlite_cannot_write_is_refused_by_the_checked_open(tmp_path, monkeypatch):
    """What os.access cannot see (chattr +i, a file system gone read-only under a node): the
    checked open makes one real write, rolled back."""
    db = tmp_path / "farm.db"
    fresh_store(db, StoreIdentity("g")).close()
    FarmStore(db, StoreIdentity("g"), check=True).close()          # a writable one passes
    before = db.read_bytes()
    import farmbot_rosplan.store.db as store_db
    real = store_db._connect

    def read_only(path):
        conn = real(path)
        conn.execute("PRAGMA query_only = ON")      # every write now fails as on a read-only file
        return conn
    monkeypatch.setattr(store_db, "_connect", read_only)
    with pytest.raises(StoreError, match=f"^{db}: cannot be written: attempt to write a readonly database"):
        FarmStore(db, StoreIdentity("g"), check=True)
    monkeypatch.undo()
    assert db.read_bytes() == before


def test_a_full_disk_under_a_running_store_is_said_as_disk_full(tmp_path):
    if os.geteuid() != 0:
        pytest.skip("mounting a tmpfs needs root")
    with tmpfs(tmp_path / "small", "1m") as mnt:
        store = fresh_store(mnt / "farm.db", StoreIdentity("g"))
        try:
            fill(mnt)                                  # the disk fills up under the running store
            with pytest.raises(StoreError, match=r"cannot write part 'kb': disk full \(database or disk is full\)"):
                store.put("kb", {"facts": ["x" * 1000] * 2000})
        finally:
            store.close()
