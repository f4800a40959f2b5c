"""Issue 20 at the launch level: a garden of a few hundred plants runs on ``domain:=task``, and a
garden too large for this machine is refused before any node starts, naming the file and the limit.

The run is kept short: 200 plants, the first transition only (sowing: about 800 actions planned,
dispatched and executed by the simulated FarmBot, in event time)."""
import json
import os
import subprocess
from pathlib import Path

from farmbot_rosplan import paths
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


def test_two_hundred_plants_are_sown_on_the_task_level_domain(tmp_path):
    garden = _garden(tmp_path, 200)
    proc, text = _launch(tmp_path, f"garden:={garden}", "domain:=task", "transitions:=1", timeout=900)
    assert proc.returncode == 0, text[-3000:]
    report = json.loads((tmp_path / "work" / "report.json").read_text())
    (record,) = report["transitions"]
    assert record["succeeded"], record
    assert record["name"] == "d0"
    assert record["plan_length"] == 802          # per plant: to the tray, a seed, to the plant, sow; 2 tool steps
    assert record["actions"]["place_seed"] == 200
    assert "Traceback" not in text


def test_a_garden_too_large_is_refused_before_any_node_starts(tmp_path):
    garden = _garden(tmp_path, 100_000, columns=1000)
    proc, text = _launch(tmp_path, f"garden:={garden}", "domain:=task", timeout=300)
    assert proc.returncode != 0, text[-2000:]
    assert str(garden) in text and "at most 5000" in text, text[-2000:]
    assert "process[" not in text                 # no node was started
    assert not (tmp_path / "work" / "report.json").exists()
