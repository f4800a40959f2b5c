"""Where the package's data and the installed tools live."""
from __future__ import annotations

import os
from pathlib import Path
from typing import Iterable, Union

from farmbot_rosplan.errors import InputError, RequestError, clip

#: src/farmbot_rosplan/paths.py -> repository root (the catkin package).
PACKAGE_ROOT = Path(__file__).resolve().parents[2]
PDDL_DIR = PACKAGE_ROOT / "pddl"
COMMON_DIR = PACKAGE_ROOT / "common"
GARDENS_DIR = COMMON_DIR / "gardens"
#: the garden when none is named: the thesis's 15 positions (every node and command; farm.launch's own
#: default repeats it, a launch file cannot import it)
DEFAULT_GARDEN = "small"
APPS_DIR = COMMON_DIR / "apps"

DOMAIN_FILES = {
    "classical": PDDL_DIR / "domain-classical.pddl",
    "cost": PDDL_DIR / "domain-cost.pddl",
    # issue 20: planned at task level, the route optimiser writes the moves (routes/tasks.py)
    "task": PDDL_DIR / "domain-task.pddl",
    # issue 21: moisture as a number, watering by the deficit in ml (planned by enhsp)
    "numeric": PDDL_DIR / "domain-numeric.pddl",
    # issue 21: the numeric domain with drying as a PDDL+ process until the next visit (enhsp)
    "processes": PDDL_DIR / "domain-processes.pddl",
}


def cache_dir() -> Path:
    """Root of installed tools (venv, Fast Downward build); see tools/setup.sh."""
    return Path(os.environ.get("FARMBOT_ROSPLAN_CACHE", Path.home() / ".cache" / "farmbot_rosplan"))


def domain_path(kind: str) -> Path:
    """The PDDL domain file of ``kind`` ('classical' or 'cost')."""
    try:
        return DOMAIN_FILES[kind]
    except KeyError:
        raise InputError(f"unknown domain kind {kind!r}; expected one of {sorted(DOMAIN_FILES)}") from None


def request_root(data_path: str, own_file: str) -> str:
    """Where a node lets service requests name files: its ``data_path``, else the
    directory of its own configured file ("" when both are empty: no request path is allowed)."""
    return data_path or (str(Path(own_file).parent) if own_file else "")


def confine(requested: str, root: Union[str, Path], field: str, also: Iterable[Union[str, Path]] = ()) -> Path:
    """``requested`` as an absolute path when it lies under ``root`` (after
    resolving ``..`` and symbolic links) or is one of ``also`` (the node's own
    configured files); else RequestError naming ``field``. Service requests name
    files a node reads or writes: without this any ROS client reads or writes any
    file as the node's user. The reason names the path only, never its content."""
    if not str(root):
        raise RequestError(f"{clip(requested)!r} refused: the node has no data_path to confine paths to", field)
    path = Path(os.path.realpath(os.path.join(os.path.realpath(root), os.fspath(requested))))
    if any(path == Path(os.path.realpath(a)) for a in also if str(a)):
        return path
    base = Path(os.path.realpath(root))
    if path != base and base not in path.parents:
        raise RequestError(f"{clip(requested)!r} is outside the node's data_path {str(base)!r}", field)
    return path
