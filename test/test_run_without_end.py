"""Issue 13 item 3, the short version of tools/long_run.py: a real farm.launch with
transitions:=0 (its own master, the simulated FarmBot on a real broker, FF, event time) runs past
the 100 records the APP controller keeps in memory, then SIGINT. The report must list every
finished transition, from the store, with Table IV summed over all of them; the nodes' logs must
rotate at log_max_mb, and the route optimiser must run on the classical domain's plans.

The garden is the small one cut to 6 of its 15 positions, in an order that zig-zags across the bed
(the optimiser has a route to shorten): 40 % of the actions a transition, for the same 115
transitions. The long run on a whole garden is tools/long_run.py's."""
import json
import os
import signal
import sqlite3
import subprocess
import time

from farmbot_rosplan import paths
from farmbot_rosplan.app.report import from_json
from farmbot_rosplan.app.totals import KEPT_RECORDS, RunTotals
from farmbot_rosplan.procs import free_port, stop_process_group
from farmbot_rosplan.store.db import peek

PAST = KEPT_RECORDS + 15
LOG_MAX_BYTES = 40_000


def _finished(db):
    return peek(db)[1]


def _garden(tmp_path):
    """small.json with six positions, named in an order that zig-zags across the bed."""
    data = json.loads((paths.GARDENS_DIR / "small.json").read_text())
    data["name"] = "small6"
    data["positions"] = [{"name": f"position{k + 1}", "x": x, "y": y, "z": 0}
                         for k, (x, y) in enumerate([(1000, 300), (5000, 1500), (2000, 1500), (4000, 300),
                                                     (3000, 900), (1000, 1500)])]
    path = tmp_path / "small6.json"
    path.write_text(json.dumps(data))
    return path


def test_a_run_without_end_reports_every_transition_and_rotates_its_logs(tmp_path):
    work, ros_home = tmp_path / "work", tmp_path / "ros_home"
    env = dict(os.environ, ROS_HOME=str(ros_home), ROS_IP="127.0.0.1",
               ROS_MASTER_URI=f"http://127.0.0.1:{free_port()}")
    out, garden = tmp_path / "stdout.log", _garden(tmp_path)
    with open(out, "wb") as f:
        proc = subprocess.Popen(["roslaunch", "farmbot_rosplan", "farm.launch", f"work_dir:={work}",
                                 f"garden:={garden}", "domain:=classical", "planner:=ff", "time_scale:=inf", "seed:=1",
                                 "transitions:=0", "view:=false", f"log_max_mb:={LOG_MAX_BYTES / 1e6}"],
                                env=env, stdout=f, stderr=subprocess.STDOUT, start_new_session=True)
    try:
        deadline = time.monotonic() + 400
        while _finished(work / "farm.db") < PAST:
            assert proc.poll() is None, f"roslaunch ended early:\n{out.read_text()[-3000:]}"
            assert time.monotonic() < deadline, f"{_finished(work / 'farm.db')} transitions in 400 s"
            time.sleep(0.5)
        os.killpg(proc.pid, signal.SIGINT)
        assert proc.wait(30) == 0, out.read_text()[-3000:]
    finally:
        stop_process_group(proc, signal.SIGINT, timeout=20)

    text = (work / "report.json").read_text()
    data = json.loads(text)
    con = sqlite3.connect(work / "farm.db")
    stored = con.execute("SELECT COUNT(*) FROM transitions").fetchone()[0]
    con.close()
    assert stored >= PAST
    # every finished transition, not the last KEPT_RECORDS the controller held
    assert data["transition_count"] == stored == len(data["transitions"]), (data["transition_count"], stored)
    assert [t["index"] for t in data["transitions"]] == list(range(stored))
    report = from_json(text)
    assert report.totals == RunTotals.of(report.transitions)
    assert data["breakdown"]["dispatch_exec_sim"] > 0
    # the classical domain's plans are route-optimised on the garden's distances (~route_garden)
    planned = [t for t in data["transitions"] if t["plan_length"]]
    assert planned and all(t["move_saved"] is not None for t in planned), planned[0]
    assert sum(t["move_saved"] > 0 for t in planned) > len(planned) / 2

    logs = [p for p in ros_home.rglob("*.log*") if p.is_file() and p.name.startswith("farmbot_action_interface")]
    names = sorted(p.name for p in logs)
    assert any(n.endswith(".log.1") for n in names), names          # it has rotated
    assert not any(n.endswith(".log.3") for n in names), names      # two backups, no more
    assert all(p.stat().st_size <= LOG_MAX_BYTES for p in logs), [(p.name, p.stat().st_size) for p in logs]
