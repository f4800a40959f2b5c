"""Issue 20 at the launch level: a garden of a few hundred plants runs on ``domain:=task``, and a
garden too large for this machine is refused before any node starts, naming the file and the limit.

The run is kept short: 200 plants, the first transition only (sowing: about 800 actions planned,
dispatched and executed by the simulated FarmBot, in event time)."""
import json
import math
import os
import re
import subprocess
from pathlib import Path

import pytest

from farmbot_rosplan import paths
from farmbot_rosplan.garden import load_garden
from farmbot_rosplan.procs import free_port


def _env(tmp_path):
    return dict(os.environ, ROS_HOME=str(tmp_path / "ros_home"), ROS_IP="127.0.0.1",
                ROS_MASTER_URI=f"http://127.0.0.1:{free_port()}")


def _garden(tmp_path: Path, n: int, columns: int = 40) -> Path:
    """n plants in a grid in the large garden's bed (6 x 1.8 m), its tool bay."""
    data = json.loads((paths.GARDENS_DIR / "large.json").read_text())
    z = data["positions"][0].get("z", 0)
    dx = (data["bed"]["x"] - 400) // columns
    dy = max(1, (data["bed"]["y"] - 200) // max(1, (n + columns - 1) // columns))
    data["name"] = f"grid{n}"
    data["positions"] = [{"name": f"position{k + 1}", "x": 200 + (k % columns) * dx,
                          "y": 100 + (k // columns) * dy, "z": z} for k in range(n)]
    path = tmp_path / f"grid{n}.json"
    path.write_text(json.dumps(data))
    return path


def _launch(tmp_path, *args, timeout):
    proc = subprocess.run(["roslaunch", "farmbot_rosplan", "farm.launch", f"work_dir:={tmp_path / 'work'}",
                           "view:=false", *args], env=_env(tmp_path), capture_output=True, text=True,
                          timeout=timeout, start_new_session=True)
    return proc, proc.stdout + proc.stderr


def _route_mm(plan: Path, garden: Path) -> float:
    """The executed plan's moves measured on the garden's coordinates (the bed's plane)."""
    g, total = load_garden(str(garden)), 0.0
    for a, b in re.findall(r"\(move (\S+) (\S+)\)", plan.read_text()):
        pa, pb = g.location(a).point, g.location(b).point
        total += math.hypot(pa.x - pb.x, pa.y - pb.y)
    return total


def test_two_hundred_plants_are_sown_on_the_task_level_domain(tmp_path):
    # garden:= alone, as a user starts it: domain:=auto picks the task level for 200 positions (issue 20.2)
    garden = _garden(tmp_path, 200)
    proc, text = _launch(tmp_path, f"garden:={garden}", "transitions:=1", timeout=900)
    assert proc.returncode == 0, text[-3000:]
    assert f"domain:=auto picked domain:=task for garden {garden}: 200 positions, more than 50" in text
    report = json.loads((tmp_path / "work" / "report.json").read_text())
    (record,) = report["transitions"]
    assert record["succeeded"], record
    assert record["name"] == "d0"
    assert record["plan_length"] == 802          # per plant: to the tray, a seed, to the plant, sow; 2 tool steps
    assert record["actions"]["place_seed"] == 200
    # the route it executed, in mm (issue 20.4): the plan's moves on the garden's coordinates
    assert record["move_mm"] == pytest.approx(_route_mm(tmp_path / "work" / "plan.pddl", garden), abs=0.1 * 802)
    assert record["move_mm"] > 200 * 2 * 100
    assert "Traceback" not in text


def test_a_garden_too_large_is_refused_before_any_node_starts(tmp_path):
    garden = _garden(tmp_path, 100_000, columns=1000)
    proc, text = _launch(tmp_path, f"garden:={garden}", "domain:=task", timeout=300)
    assert proc.returncode != 0, text[-2000:]
    assert str(garden) in text and "at most 5000" in text, text[-2000:]
    assert "process[" not in text                 # no node was started
    assert not (tmp_path / "work" / "report.json").exists()
