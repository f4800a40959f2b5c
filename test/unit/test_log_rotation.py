"""Bounded log growth: the nodes' logging configuration that farm.launch installs
(config/python_logging.conf through ROS_PYTHON_LOG_CONFIG_FILE) rotates each node's file at
FARMBOT_ROSPLAN_LOG_MAX_BYTES with 2 backups, read as rosgraph reads it."""
import os
import re
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
CONFIG = REPO / "config" / "python_logging.conf"
LAUNCH = REPO / "launch" / "farm.launch"


def test_a_node_log_keeps_at_most_three_files_of_the_set_size(tmp_path):
    log = tmp_path / "node-1.log"
    code = ("import logging, logging.config\n"
            f"logging.config.fileConfig({str(CONFIG)!r}, disable_existing_loggers=False)\n"
            "for i in range(5000):\n"
            "    logging.getLogger('rosout').info('line %05d %s', i, 'x' * 80)\n")
    env = dict(os.environ, ROS_LOG_FILENAME=str(log), FARMBOT_ROSPLAN_LOG_MAX_BYTES="20000")
    subprocess.run([sys.executable, "-c", code], env=env, check=True, capture_output=True, timeout=60)
    files = sorted(p.name for p in tmp_path.iterdir())
    assert files == ["node-1.log", "node-1.log.1", "node-1.log.2"], files
    assert all((tmp_path / f).stat().st_size <= 20000 for f in files)
    assert "line 04999" in log.read_text()          # the newest lines are kept


def test_farm_launch_installs_it_for_every_node():
    text = LAUNCH.read_text()
    assert re.search(r'<env name="ROS_PYTHON_LOG_CONFIG_FILE" value="\$\(find farmbot_rosplan\)/config/'
                     r'python_logging.conf" />', text)
    assert '<arg name="log_max_mb" default="10" />' in text
    # before the first node or include, so that it applies to all of them
    assert text.index("ROS_PYTHON_LOG_CONFIG_FILE") < text.index("<include")
