"""The rostest tier: each test/rostest/*.test file under its own ROS master.

rostest starts a fresh roscore for every file; this wrapper makes a failing
rostest fail the pytest run (``catkin_make run_tests`` would exit 0).
"""
import os
import subprocess
from pathlib import Path

import pytest

ROSTESTS = sorted((Path(__file__).parent / "rostest").glob("*.test"))


@pytest.mark.parametrize("test_file", ROSTESTS, ids=[p.stem for p in ROSTESTS])
def test_rostest(test_file, tmp_path):
    env = dict(os.environ, ROS_HOME=str(tmp_path), ROS_IP="127.0.0.1")
    proc = subprocess.run(["rostest", "--text", str(test_file)], env=env,
                          stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                          text=True, timeout=1500)
    tail = proc.stdout[-8000:]
    assert proc.returncode == 0, f"rostest {test_file.name} failed (exit {proc.returncode}):\n{tail}"
    summary = proc.stdout.split("SUMMARY")[-1]
    assert "RESULT: SUCCESS" in summary, f"rostest {test_file.name} did not report success:\n{tail}"
