"""Shared pytest configuration: the core is importable from src/ even before
the catkin build (the ROS layer needs the built workspace); the order of the
tiers, and how pytest-xdist may share them out (tools/run_tests.sh)."""
import sys
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src"
TESTS = Path(__file__).resolve().parent
try:
    import farmbot_rosplan  # noqa: F401  (the catkin devel space, with generated messages)
except ImportError:
    sys.path.insert(0, str(SRC))


def _tier(item) -> int:
    """0 a launch-level test (test/test_*.py), 1 a rostest (test_rostests.py), 2 the unit tier."""
    path = Path(item.path)
    if path.parent != TESTS:
        return 2
    return 1 if path.name == "test_rostests.py" else 0


@pytest.hookimpl(tryfirst=True)       # before pytest-xdist reads the groups (3.8 does so in this hook)
def pytest_collection_modifyitems(config, items):
    """The launch-level tests first, then the rostests, then the unit tier: the longest first, so
    that with ``-n 2 --dist loadgroup --no-loadscope-reorder`` (tools/run_tests.sh, when
    pytest-xdist is installed) the two workers end at about the same time. Under xdist the tests
    of one module stay on one worker, in order (a module's fixtures, such as test_faults' shared
    launch, are made once), except the rostests: each has a master of its own."""
    items.sort(key=_tier)           # stable: each tier keeps its order
    if not config.pluginmanager.hasplugin("xdist"):
        return
    for item in items:
        if _tier(item) != 1:
            item.add_marker(pytest.mark.xdist_group(item.nodeid.split("::")[0]))
