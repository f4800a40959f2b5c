"""Shared pytest configuration: the core is importable from src/ even before
the catkin build (the ROS layer needs the built workspace)."""
import sys
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src"
try:
    import farmbot_rosplan  # noqa: F401  (the catkin devel space, with generated messages)
except ImportError:
    sys.path.insert(0, str(SRC))
