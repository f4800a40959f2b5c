"""Issue 21 at the launch level: ``farm.launch domain:=numeric`` (Kairos, its default planner) and
``domain:=processes`` (ENHSP; the simulated FarmBot on a real broker, event time) seeds, checks the soil and waters the small garden by the millilitre. The
report's records and totals carry what the simulator measured (water_ml > 0 in the watering, runoff
and stress alongside), and the KB's moisture is a number per plant, visible through ROSPlan's
``/rosplan_knowledge_base/state/functions`` while the nodes run."""
import json
import os
import signal
import subprocess
import time

import pytest
import yaml

from farmbot_rosplan.launchcheck import read_fresh_report
from farmbot_rosplan.procs import free_port, stop_process_group


def _run_three(tmp_path, domain, functions):
    """farm.launch domain:=DOMAIN on the small garden until its report has 3 transitions (d0 sows,
    d1 checks the soil, d2 waters; the limit is generous for a loaded machine), then the KB's
    values of each of ``functions`` through ROSPlan's service while the nodes still run:
    (report, work_dir, {function: {args: value}})."""
    work = tmp_path / "work"
    env = dict(os.environ, ROS_HOME=str(tmp_path / "ros_home"), ROS_IP="127.0.0.1",
               ROS_MASTER_URI=f"http://127.0.0.1:{free_port()}")
    out = tmp_path / "stdout.log"
    since = time.time()
    with open(out, "wb") as f:
        proc = subprocess.Popen(["roslaunch", "farmbot_rosplan", "farm.launch", f"work_dir:={work}", "garden:=small",
                                 f"domain:={domain}", "transitions:=3", "seed:=1", "view:=false",
                                 "planner_time_limit:=60", "shutdown_on_finish:=false"],
                                env=env, stdout=f, stderr=subprocess.STDOUT, start_new_session=True)
    try:
        deadline = time.monotonic() + 400
        report = None
        while report is None or report.get("transition_count", 0) < 3:
            assert proc.poll() is None, f"roslaunch ended early:\n{out.read_text()[-3000:]}"
            assert time.monotonic() < deadline, f"no report of 3 transitions in 400 s:\n{out.read_text()[-3000:]}"
            time.sleep(1.0)
            report = read_fresh_report(str(work / "report.json"), since)
        values = {}
        for name in functions:
            call = subprocess.run(["rosservice", "call", "/rosplan_knowledge_base/state/functions",
                                   f"predicate_name: '{name}'"], env=env, capture_output=True, text=True, timeout=60)
            assert call.returncode == 0, call.stdout + call.stderr
            values[name] = {tuple(v["value"] for v in item["values"]): item["function_value"]
                            for item in yaml.safe_load(call.stdout)["attributes"]}
        os.killpg(proc.pid, signal.SIGINT)
        proc.wait(40)
    finally:
        stop_process_group(proc, signal.SIGINT, timeout=20)
    return report, work, values


def test_a_numeric_run_waters_by_the_millilitre_and_the_kb_holds_moisture_as_numbers(tmp_path):
    report, work, values = _run_three(tmp_path, "numeric", ("moisture",))
    assert report["completed"], report.get("stop_reason")
    d2 = next(t for t in report["transitions"] if t["name"] == "d2")
    assert d2["succeeded"] and d2["planner"] == "kairos", d2
    assert d2["actions"].get("water_plant", 0) > 0, d2["actions"]
    assert d2["water_ml"] > 0 and d2["runoff_ml"] is not None and d2["stress_plant_s"] >= 0, d2
    totals = report["totals"]
    assert totals["water_ml"] == sum(t["water_ml"] for t in report["transitions"]) > 0
    assert totals["stress_plant_s"] > 0 and totals["runoff_ml"] >= 0
    printed = subprocess.run(["farm_report", str(work / "report.json")], capture_output=True, text=True, timeout=60)
    assert "ml dispensed" in printed.stdout and "plant-s below threshold" in printed.stdout, printed.stdout[-2000:]

    # (= (moisture plantN) X) for every plant: the soil check's readings, and after the watering the
    # numeric effect's (assign (moisture ?p) (target ?p)): the default crop's 60 %
    moisture = {args[0]: value for args, value in values["moisture"].items()}
    assert set(moisture) == {f"plant{i}" for i in range(1, 16)}, moisture
    assert all(0 <= v <= 100 for v in moisture.values()), moisture
    watered = d2["actions"]["water_plant"]
    assert sum(v == 60.0 for v in moisture.values()) == watered, (moisture, watered)
    stored = json.loads((work / "report.json").read_text())
    assert stored["config"].get("transitions") == 3


def test_a_processes_run_waters_what_lasts_until_the_measured_next_visit(tmp_path):
    """domain:=processes (PDDL+): before d2 the controller writes (horizon), the device's seconds
    since the run began (d0 and d1: d2 has not run yet); ENHSP's plan waters each plant to its
    threshold plus what it loses over that time, waits for the next visit and confirms it."""
    report, _, values = _run_three(tmp_path, "processes", ("horizon", "moisture"))
    assert report["completed"], report.get("stop_reason")
    d0, d1, d2 = report["transitions"]
    assert d2["succeeded"] and d2["planner"] == "enhsp", d2
    actions = d2["actions"]
    assert actions.get("water_plant", 0) + actions.get("fill_plant", 0) == 15, actions
    assert actions.get("wait_for_next_visit") == 1 and actions.get("confirm_watered", 0) + \
        actions.get("confirm_filled", 0) == 15, actions
    assert d2["water_ml"] > 0
    (horizon,) = values["horizon"].values()
    assert horizon == round(d0["exec_device"] + d1["exec_device"]), (horizon, d0["exec_device"], d1["exec_device"])
    # each plant was raised to what lasts `horizon` s: the default crop's 50 % + 0.02 %/s
    moisture = list(values["moisture"].values())
    assert len(moisture) == 15 and all(v == pytest.approx(min(100.0, 50 + 0.02 * horizon)) for v in moisture), moisture


def test_a_crop_missing_from_the_table_is_refused_before_any_node_starts(tmp_path):
    from farmbot_rosplan import paths
    data = json.loads((paths.GARDENS_DIR / "small.json").read_text())
    data["positions"][2]["crop"] = "kiwi"
    garden = tmp_path / "kiwi.json"
    garden.write_text(json.dumps(data))
    env = dict(os.environ, ROS_HOME=str(tmp_path / "ros_home"), ROS_IP="127.0.0.1",
               ROS_MASTER_URI=f"http://127.0.0.1:{free_port()}")
    proc = subprocess.run(["farm_launch", f"garden:={garden}", "domain:=numeric", "view:=false",
                           f"work_dir:={tmp_path / 'work'}"], env=env, capture_output=True, text=True, timeout=120,
                          start_new_session=True)
    text = proc.stdout + proc.stderr
    assert proc.returncode != 0, text[-2000:]
    assert "positions[2] (position3): crop 'kiwi' is not in the crop table" in text, text[-2000:]
    assert "process[" not in text                 # no node was started
