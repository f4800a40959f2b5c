"""Where the package's data and the installed tools live."""
from __future__ import annotations

import os
from pathlib import Path

#: src/farmbot_rosplan/paths.py -> repository root (the catkin package).
PACKAGE_ROOT = Path(__file__).resolve().parents[2]
PDDL_DIR = PACKAGE_ROOT / "pddl"
COMMON_DIR = PACKAGE_ROOT / "common"
GARDENS_DIR = COMMON_DIR / "gardens"
APPS_DIR = COMMON_DIR / "apps"

DOMAIN_FILES = {
    "classical": PDDL_DIR / "domain-classical.pddl",
    "cost": PDDL_DIR / "domain-cost.pddl",
}


def cache_dir() -> Path:
    """Root of installed tools (venv, Fast Downward build); see tools/setup.sh."""
    return Path(os.environ.get("FARMBOT_ROSPLAN_CACHE", Path.home() / ".cache" / "farmbot_rosplan"))


def domain_path(kind: str) -> Path:
    """The PDDL domain file of ``kind`` ('classical' or 'cost')."""
    try:
        return DOMAIN_FILES[kind]
    except KeyError:
        raise ValueError(f"unknown domain kind {kind!r}; expected one of {sorted(DOMAIN_FILES)}") from None
