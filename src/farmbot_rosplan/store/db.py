"""The farm's store: one SQLite file (stdlib sqlite3, WAL mode) that several nodes share.

Schema (version 1)::

    header(id = 1, schema, garden, domain, program, created, device)   -- what this state belongs to
    state(part PRIMARY KEY, value JSON, updated)                -- one row per owner:
        kb       the KB's objects, facts, goals, metric               (rosplan_knowledge_base)
        kb/functions/NAME  one function's values (written only when they changed)
        program  program state, history counts, pending transition  (app_controller)
        device   kept weed coordinates, last device status          (farmbot_action_interface)
        sim      the simulated FarmBot and its garden                (farmbot_sim)
    transitions(idx PRIMARY KEY, record JSON)                   -- one row per finished transition

Each part has one writer, and each write is one transaction, so a process killed
at any moment leaves every part as it was after its last completed write. The
header names the garden, the domain and the program (by name and a digest of
their content) and the simulated FarmBot's device id; a file that is not such a store, or
one of another garden, domain, program or device, is refused with its path and the reason,
and nothing of it is loaded. (A header without a device, written before it was recorded
or for a real FarmBot, whose id is known only after the login, leaves the device unchecked.) WAL with ``synchronous=NORMAL`` survives a killed process; a power
cut may lose the last writes (never corrupts): that is an action in flight,
which a resume re-reads from the device.
"""
from __future__ import annotations

import contextlib
import hashlib
import json
import logging
import os
import sqlite3
import time
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Dict, Iterator, Mapping, Optional, Tuple

from farmbot_rosplan.errors import InputError

log = logging.getLogger(__name__)

SCHEMA_VERSION = 1

_SCHEMA = """
CREATE TABLE header (id INTEGER PRIMARY KEY CHECK (id = 1), schema INTEGER NOT NULL, garden TEXT NOT NULL,
                     domain TEXT NOT NULL, program TEXT NOT NULL, created TEXT NOT NULL,
                     device TEXT NOT NULL DEFAULT '');
CREATE TABLE state (part TEXT PRIMARY KEY, value TEXT NOT NULL, updated TEXT NOT NULL);
CREATE TABLE transitions (idx INTEGER PRIMARY KEY, record TEXT NOT NULL);
"""


class StoreError(InputError):
    """A store that cannot be used: str() is ``PATH: reason``."""


@dataclass(frozen=True)
class StoreIdentity:
    """What a stored state belongs to: ``name@digest`` for the garden, the domain and the program,
    and the FarmBot's device id (several FarmBots, one store each: docs/multi_farmbot.md).

    A node checks the fields it knows; "" = not checked."""

    garden: str = ""
    domain: str = ""
    program: str = ""
    device: str = ""


def _digest(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()[:16]


def identity_of(garden=None, domain=None, program=None, device: str = "") -> StoreIdentity:
    """The identity of a garden (garden.Garden), a domain (pddl.model.Domain) and a program
    (app.model.Program); each optional. Digests are of the content, so a renamed copy of the
    same file is the same garden, and an edited one is not."""
    def canon(value) -> bytes:
        return json.dumps(value, sort_keys=True, separators=(",", ":"), default=str).encode()

    g = ""
    if garden is not None:   # its words are not the garden
        g = f"{garden.name}@{_digest(canon({k: v for k, v in asdict(garden).items() if k != 'description'}))}"
    d = ""
    if domain is not None:   # not its file name: the same domain read from another path is the same
        d = f"{domain.name}@{_digest(canon({k: v for k, v in asdict(domain).items() if k != 'source'}))}"
    p = f"{Path(program.source).stem or 'program'}@{_digest(canon(program.to_json()))}" if program is not None else ""
    return StoreIdentity(g, d, p, device or "")


def _now() -> str:
    return time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())


class FarmStore:
    """An open store. ``FarmStore(path, expect)`` opens an existing one and checks its
    header against ``expect`` (StoreError, nothing loaded, on any mismatch);
    ``fresh_store`` makes a new one. Not shared between threads without a lock."""

    def __init__(self, path, expect: StoreIdentity = StoreIdentity(), check: bool = False):
        self.path = Path(path)
        if not self.path.is_file():
            raise StoreError("no stored state here (start without resume:=true to begin one)", str(self.path))
        _check_writable(self.path)
        self._db = _connect(self.path)
        try:
            if check:
                _check_integrity(self._db, self.path)
                _check_write(self._db, self.path)
            self.identity = _read_header(self._db, self.path)
            _compare(self.identity, expect, self.path)
        except BaseException:
            self._db.close()
            raise

    @contextlib.contextmanager
    def _said(self, what: str):
        """A file that went bad under a running node: a StoreError with the path, not a traceback."""
        try:
            yield
        except sqlite3.Error as err:
            raise StoreError(f"cannot {what}: {_what_went_wrong(err)}", str(self.path)) from None

    # --- parts ------------------------------------------------------------------------
    def get(self, part: str) -> Optional[dict]:
        with self._said(f"read part {part!r}"):
            row = self._db.execute("SELECT value FROM state WHERE part = ?", (part,)).fetchone()
        if row is None:
            return None
        try:
            return json.loads(row[0])
        except ValueError as err:
            raise StoreError(f"part {part!r} is not JSON: {err}", str(self.path)) from None

    def put(self, part: str, value: Mapping) -> None:
        text = json.dumps(value, separators=(",", ":"))
        with self._said(f"write part {part!r}"), self._db:
            self._db.execute("INSERT OR REPLACE INTO state (part, value, updated) VALUES (?, ?, ?)",
                             (part, text, _now()))

    def put_many(self, parts: Mapping[str, Mapping]) -> None:
        """Several parts in one transaction (all or none)."""
        now = _now()
        with self._said(f"write parts {', '.join(parts)}"), self._db:
            self._db.executemany("INSERT OR REPLACE INTO state (part, value, updated) VALUES (?, ?, ?)",
                                 [(p, json.dumps(v, separators=(",", ":")), now) for p, v in parts.items()])

    def parts_under(self, prefix: str) -> Dict[str, dict]:
        """Every part named ``prefix...``."""
        with self._said(f"read the parts under {prefix!r}"):
            rows = self._db.execute("SELECT part, value FROM state WHERE substr(part, 1, ?) = ?",
                                    (len(prefix), prefix)).fetchall()
        try:
            return {p: json.loads(v) for p, v in rows}
        except ValueError as err:
            raise StoreError(f"a part under {prefix!r} is not JSON: {err}", str(self.path)) from None

    # --- transitions ---------------------------------------------------------------------
    def finish_transition(self, index: int, record: Mapping, program: Mapping) -> None:
        """A finished transition's record and the program state after it, in one transaction."""
        with self._said(f"write transition {index}"), self._db:
            self._db.execute("INSERT OR REPLACE INTO transitions (idx, record) VALUES (?, ?)",
                             (index, json.dumps(record, separators=(",", ":"))))
            self._db.execute("INSERT OR REPLACE INTO state (part, value, updated) VALUES (?, ?, ?)",
                             ("program", json.dumps(program, separators=(",", ":")), _now()))

    def iter_transitions(self) -> Iterator[dict]:
        """The records in order, read a batch at a time (a run of any length, in little memory)."""
        with self._said("read the transitions"):
            cursor = self._db.execute("SELECT idx, record FROM transitions ORDER BY idx")
        while True:
            with self._said("read the transitions"):
                rows = cursor.fetchmany(256)
            if not rows:
                return
            for idx, text in rows:
                try:
                    yield json.loads(text)
                except ValueError as err:
                    raise StoreError(f"transition record {idx} is not JSON: {err}", str(self.path)) from None

    def close(self) -> None:
        self._db.close()

    def __enter__(self) -> "FarmStore":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def peek(path) -> Tuple[Optional[dict], int]:
    """``(program part, finished transitions)`` of the store at ``path``, read-only and without
    the identity check, for watching a running farm from outside (tools/long_run.py, the tests);
    ``(None, 0)`` while there is no readable store there yet."""
    try:
        db = sqlite3.connect(f"file:{path}?mode=ro", uri=True, timeout=5)
        try:
            row = db.execute("SELECT value FROM state WHERE part = 'program'").fetchone()
            done = db.execute("SELECT COUNT(*) FROM transitions").fetchone()[0]
        finally:
            db.close()
    except sqlite3.Error:
        return None, 0
    try:
        return (json.loads(row[0]) if row else None), int(done)
    except ValueError:
        return None, int(done)


def fresh_store(path, identity: StoreIdentity) -> FarmStore:
    """A new, empty store at ``path`` with ``identity`` in its header. An existing file
    there is kept as ``PATH.old`` (one generation, its WAL with it), never deleted. Refused
    (store.lock.RunLockHeld) while a live run holds the lock of the store's directory: its
    farm.db is in use and is not moved aside."""
    from farmbot_rosplan.store.lock import check_free
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    check_free(path.parent)
    old = Path(str(path) + ".old")
    try:
        for suffix in ("", "-wal", "-shm"):
            src, dst = Path(str(path) + suffix), Path(str(old) + suffix)
            if dst.exists():
                dst.unlink()
            if src.exists():
                os.replace(src, dst)
    except OSError as err:    # a read-only or full file system, said as such (fileio.describe_os_error)
        from farmbot_rosplan.fileio import describe_os_error
        raise StoreError(f"cannot keep the previous state as {old.name}: {describe_os_error(err)}", str(path)) from None
    if old.exists():
        log.info("store: the previous state at %s is kept as %s", path, old)
    _check_writable(path)
    db = _connect(path)
    try:
        with db:
            for statement in filter(str.strip, _SCHEMA.split(";")):
                db.execute(statement)
            db.execute("INSERT INTO header (id, schema, garden, domain, program, created, device) "
                       "VALUES (1, ?, ?, ?, ?, ?, ?)",
                       (SCHEMA_VERSION, identity.garden, identity.domain, identity.program, _now(), identity.device))
    finally:
        db.close()
    return FarmStore(path, identity)


def _connect(path: Path) -> sqlite3.Connection:
    try:
        db = sqlite3.connect(str(path), timeout=30.0, isolation_level="DEFERRED", check_same_thread=False)
        mode = db.execute("PRAGMA journal_mode=WAL").fetchone()[0]
        db.execute("PRAGMA synchronous=NORMAL")
    except sqlite3.DatabaseError as err:
        raise StoreError(f"not a farm store: {err}", str(path)) from None
    if str(mode).lower() != "wal":
        db.close()
        raise StoreError(f"cannot use WAL mode (journal mode {mode})", str(path))
    return db


def _what_went_wrong(err: sqlite3.Error) -> str:
    """SQLite's words, with what they mean to a user first when it is the disk (fileio's words)."""
    name = getattr(err, "sqlite_errorname", "")          # Python 3.11+
    text = str(err)
    if name == "SQLITE_FULL" or "disk is full" in text:
        return f"disk full ({text})"
    if name.startswith("SQLITE_READONLY") or "readonly database" in text:
        return f"read-only ({text})"
    return text


def _check_writable(path: Path) -> None:
    """A store that cannot be written is refused at start, not when the first save fails in a
    running node: the file, and its directory (SQLite writes its WAL and shared memory beside it)."""
    for target in (path, path.parent):
        if target.exists() and not os.access(target, os.W_OK):
            try:
                read_only = bool(os.statvfs(target).f_flag & os.ST_RDONLY)
            except OSError:
                read_only = False
            what = "a read-only file system" if read_only else \
                "not writable (its permissions, or an attribute such as chattr +i)"
            name = "the store" if target == path else f"its directory {target}"
            raise StoreError(f"cannot be written: {name} is {what}", str(path))


def _check_write(db: sqlite3.Connection, path: Path) -> None:
    """One real write (rolled back): what os.access cannot see (chattr +i, a file system
    that went read-only, a full disk that refuses the WAL)."""
    try:
        db.execute("BEGIN IMMEDIATE")
        db.execute("UPDATE header SET created = created WHERE id = 1")
        db.rollback()
    except sqlite3.Error as err:
        db.rollback()
        raise StoreError(f"cannot be written: {err}", str(path)) from None


def _check_integrity(db: sqlite3.Connection, path: Path) -> None:
    try:
        result = [r[0] for r in db.execute("PRAGMA quick_check").fetchall()]
    except sqlite3.DatabaseError as err:
        raise StoreError(f"corrupt: {err}", str(path)) from None
    if result != ["ok"]:
        raise StoreError(f"corrupt: {'; '.join(map(str, result[:3]))}", str(path))


def _read_header(db: sqlite3.Connection, path: Path) -> StoreIdentity:
    try:
        tables = {r[0] for r in db.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}
        if not {"header", "state", "transitions"} <= tables:
            raise StoreError(f"not a farm store: tables {', '.join(sorted(tables)) or 'none'} "
                             f"(want header, state, transitions)", str(path))
        # a store from before the device was recorded has no such column: its device is ""
        columns = {r[1] for r in db.execute("PRAGMA table_info(header)")}
        device = "device" if "device" in columns else "''"
        rows = db.execute(f"SELECT schema, garden, domain, program, {device} FROM header").fetchall()
    except sqlite3.DatabaseError as err:
        raise StoreError(f"not a farm store: {err}", str(path)) from None
    if len(rows) != 1:
        raise StoreError(f"not a farm store: {len(rows)} header rows", str(path))
    schema, garden, domain, program, device = rows[0]
    if schema != SCHEMA_VERSION:
        raise StoreError(f"schema version {schema}, this farmbot_rosplan reads {SCHEMA_VERSION}", str(path))
    return StoreIdentity(str(garden), str(domain), str(program), str(device))


def _compare(stored: StoreIdentity, expect: StoreIdentity, path: Path) -> None:
    bad = [f"{f.name}: stored {getattr(stored, f.name)!r}, this run {getattr(expect, f.name)!r}"
           for f in fields(StoreIdentity)
           if getattr(expect, f.name) and getattr(expect, f.name) != getattr(stored, f.name)
           and (f.name != "device" or stored.device)]   # no device in the header: not recorded
    if bad:
        raise StoreError("the stored state is of another " + "; another ".join(bad) +
                         " (start without resume:=true to begin a new one; the old file is kept as .old)", str(path))
