"""Issue 12, items 6 and 10 at the launch level: farm.launch with a garden whose names are
not PDDL names stops before any node starts, naming the file and the field (it used to
start every node, lose the KB, and end 65 s later with exit code 0); planner:=warp ends
the run at once with the known planners listed."""
import json
import os
import subprocess
from pathlib import Path

from farmbot_rosplan import paths
from farmbot_rosplan.procs import free_port


def _env(tmp_path):
    return dict(os.environ, ROS_HOME=str(tmp_path / "ros_home"), ROS_IP="127.0.0.1",
                ROS_MASTER_URI=f"http://127.0.0.1:{free_port()}")


def test_a_garden_with_a_bad_name_stops_farm_launch_before_any_node(tmp_path):
    data = json.loads((paths.GARDENS_DIR / "small.json").read_text())
    data["positions"][1]["name"] = "pos.1"
    garden = tmp_path / "bad.json"
    garden.write_text(json.dumps(data))
    proc = subprocess.run(["roslaunch", "farmbot_rosplan", "farm.launch", f"garden:={garden}",
                           f"work_dir:={tmp_path / 'work'}"], env=_env(tmp_path), capture_output=True, text=True,
                          timeout=120, start_new_session=True)
    text = proc.stdout + proc.stderr
    assert proc.returncode != 0, text[-2000:]
    assert f"{garden}: positions[1].name" in text, text[-2000:]
    assert "process[" not in text                 # no node was started


def test_an_unknown_planner_ends_farm_launch_with_the_known_ones(tmp_path):
    work = tmp_path / "work"
    proc = subprocess.run(["roslaunch", "farmbot_rosplan", "farm.launch", "planner:=warp", f"work_dir:={work}",
                           "view:=false"], env=_env(tmp_path), capture_output=True, text=True, timeout=300,
                          start_new_session=True)
    text = proc.stdout + proc.stderr
    report = json.loads((work / "report.json").read_text())
    assert "unknown planner 'warp'; the known planners are lama, lama-first, ff" in report["stop_reason"], text[-2000:]
    assert report["transitions"] == []
