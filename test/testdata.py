"""Test data that both tiers use (test/unit and test/rostest): the plans in test/data/plans/.

A helper module, not a test. pytest finds it through test/conftest.py (its directory is on
sys.path); the rostest nodes through test/rostest/rostest_base.py.
"""
import contextlib
import errno
import os
import subprocess
from pathlib import Path
from typing import List, Optional, Tuple

DATA = Path(__file__).resolve().parent / "data"
PLANS = DATA / "plans"


def plan_lines(name: str, first: Optional[int] = None) -> List[str]:
    """The steps of ``data/plans/NAME.plan``, one ``(op arg ...)`` a line, without the ``;``
    comments; only the first ``first`` of them when given."""
    lines = (line.split(";", 1)[0].strip() for line in (PLANS / f"{name}.plan").read_text().splitlines())
    return [line for line in lines if line][:first]


def plan_text(name: str, first: Optional[int] = None) -> str:
    """The plan as a planner writes it: a step a line, each line ending in a newline."""
    return "".join(f"{line}\n" for line in plan_lines(name, first))


def plan_steps(name: str, first: Optional[int] = None) -> List[Tuple[str, ...]]:
    """The plan as ``(op, arg, ...)`` tuples, for ``Plan.from_steps``."""
    return [tuple(line.strip("()").split()) for line in plan_lines(name, first)]


@contextlib.contextmanager
def tmpfs(path: Path, size: str):
    """A tmpfs of ``size`` (mount's -o size=) mounted at the new directory ``path`` for the
    block, unmounted after it (lazily: a node of a stopped launch may still hold a file).
    Mounting needs root: the caller skips without it (``pytest.skip``)."""
    path.mkdir()
    subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(path)], check=True)
    try:
        yield path
    finally:
        subprocess.run(["umount", "-l", str(path)], check=False)


def fill(directory: Path) -> None:
    """Writes ``directory/filler`` until its file system is full (one that is full already, so that
    not even the file can be made, is left as it is)."""
    try:
        f = open(directory / "filler", "wb")
    except OSError as err:
        if err.errno != errno.ENOSPC:
            raise
        return
    with f:
        try:
            while True:
                f.write(b"\0" * 65536)
                f.flush()
        except OSError:
            pass
        try:
            os.fsync(f.fileno())
        except OSError:
            pass
