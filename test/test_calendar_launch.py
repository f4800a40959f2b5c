"""Issue 23: a farm on a calendar, through farm.launch. The thesis's program on a daily calendar
(common/apps/thesis_daily.json) on the small garden in event time, the garden's clock set by
start_time:= to 1 June 2026 05:00 in Berlin: one simulated day, then the same day killed with
SIGKILL during the 07:00 check and resumed six simulated hours later. Each launch has its own
master, broker and work dir; a launch that runs too long is stopped by its PIDs."""
import json
import os
import re
import signal
import sqlite3
import subprocess
import time
from datetime import datetime, timedelta

import pytest

from farmbot_rosplan.paths import APPS_DIR
from farmbot_rosplan.procs import free_port
from farmbot_rosplan.store.db import peek

import launches
from launches import kill_when

START = "2026-06-01T05:00:00+02:00"
#: one day: sowing, the 07:00 check and its watering, the 09:00 look for weeds and the pulling,
#: the 19:00 check and its watering
DAY = 7
# planner_time_limit 30: lama-first plans a transition in about 2 s, but at a load average of 20 it
# once ran out of the default 5 s (a run on a calendar stops at a failed transition, as any run)
ARGS = ["garden:=small", "domain:=cost", "time_scale:=inf", "seed:=1", "view:=false", "planner_time_limit:=30",
        f"app:={APPS_DIR / 'thesis_daily.json'}"]


def berlin(hour, minute=0):
    return datetime.fromisoformat(f"2026-06-01T{hour:02d}:{minute:02d}:00+02:00")


class Launch(launches.Launch):
    """farm.launch with this file's ARGS; a run over its time is a failure that shows the log."""

    def __init__(self, tmp_path, name, work, *extra):
        super().__init__(tmp_path, name, work, *ARGS, *extra)

    def wait(self, timeout=420):
        try:
            return super().wait(timeout)
        except subprocess.TimeoutExpired:
            raise AssertionError(f"the launch took over {timeout} s:\n{self.tail()}") from None


def _records(work):
    report = json.loads((work / "report.json").read_text())
    return report, report["transitions"]


def _check_times(records):
    """Every scheduled run within 1 simulated minute of its due time, none twice, none overlapping."""
    dues = [(r["name"], r["due"]) for r in records if r["kind"] == "scheduled"]
    assert len(dues) == len(set(dues)), dues
    for r in records:
        assert r["started"], r
        if r["kind"] == "scheduled":
            late = datetime.fromisoformat(r["started"]) - datetime.fromisoformat(r["due"])
            assert timedelta(0) <= late <= timedelta(minutes=1), r
    for before, after in zip(records, records[1:]):
        ends = datetime.fromisoformat(before["started"]) + timedelta(seconds=before["exec_device"])
        assert ends <= datetime.fromisoformat(after["started"]) + timedelta(seconds=1), (before, after)


def test_a_simulated_day_on_the_calendar_runs_each_due_run_at_its_time_once(tmp_path):
    work = tmp_path / "day"
    launch = Launch(tmp_path, "day", work, f"start_time:={START}", f"transitions:={DAY}")
    assert launch.wait() == 0, launch.text()[-3000:]
    report, records = _records(work)
    assert report["completed"], report["stop_reason"]
    assert [(r["name"], r["kind"], r["due"]) for r in records] == [
        ("d0", "follow-up", ""),
        ("d1", "scheduled", "2026-06-01T07:00:00+02:00"), ("d2", "follow-up", ""),
        ("d3", "scheduled", "2026-06-01T09:00:00+02:00"), ("d4", "follow-up", ""),
        ("d1", "scheduled", "2026-06-01T19:00:00+02:00"), ("d2", "follow-up", "")]
    assert records[0]["started"] == START and all(r["succeeded"] for r in records)
    _check_times(records)
    # the gantry parked before each wait, and the wait was the device's (event time)
    text = launch.text()
    assert text.count("parked: (tool-mount-free), (farmbot-at home)") >= 3, text[-3000:]
    assert "waiting until 2026-06-01T19:00:00+02:00" in text


def _kill_during(launch, db, name):
    """SIGKILL the whole launch while ``name`` is pending in its dispatch."""
    return kill_when(launch, db, lambda program, _: program.get("pending") == name
                     and program.get("phase") == "dispatching", f"{name} dispatching", timeout=300)


def test_killed_during_the_0700_check_and_resumed_six_hours_later(tmp_path):
    work = tmp_path / "cut"
    first = Launch(tmp_path, "part1", work, f"start_time:={START}", f"transitions:={DAY}")
    try:
        killed = _kill_during(first, work / "farm.db", "d1")
    finally:
        first.stop()
    assert killed["calendar"]["run"]["due"] == "2026-06-01T07:00:00+02:00"
    # back six simulated hours after the check began: the garden's clock says 13:00
    resumed = Launch(tmp_path, "part2", work, "resume:=true", "start_time:=2026-06-01T13:00:00+02:00",
                     f"transitions:={DAY}")
    assert resumed.wait() == 0, resumed.text()[-3000:]
    report, records = _records(work)
    assert report["completed"], report["stop_reason"]
    # the check it died in is realized again for its own due time (not taken twice); watering
    # follows; the 09:00 look for weeds (no window) runs once, late, at 13:xx; then 19:00's check
    assert [(r["name"], r["kind"], r["due"]) for r in records] == [
        ("d0", "follow-up", ""),
        ("d1", "scheduled", "2026-06-01T07:00:00+02:00"), ("d2", "follow-up", ""),
        ("d3", "scheduled", "2026-06-01T09:00:00+02:00"), ("d4", "follow-up", ""),
        ("d1", "scheduled", "2026-06-01T19:00:00+02:00"), ("d2", "follow-up", "")]
    late = records[3]
    assert berlin(13) <= datetime.fromisoformat(late["started"]) <= berlin(14), late
    assert records[2]["started"] >= "2026-06-01T13:00:00+02:00"
    # the rest of the day as if uninterrupted: 19:00's check at 19:00
    assert datetime.fromisoformat(records[5]["started"]) - berlin(19) <= timedelta(minutes=1)
    assert all(r["succeeded"] for r in records)
    # the garden aged over the six hours it was down: before any run the device waited the gap in
    # event time, so its clock (seconds since the farm began at 05:00) went past 19:00's check, and
    # the garden's time at the device's second 0 is still 05:00's (without it: 6 h later)
    text = resumed.text()
    # down from the kill during the 07:00 check (07:0x on the device) to 13:00
    assert re.search(r"and the device's at 2026-06-01T07:\d\d:\d\d(\.\d+)?\+02:00: down (5:[0-5]\d|6:00):\d\d: "
                     r"the device waits \d+ s of event time so that the garden ages over the downtime", text), text[-3000:]
    assert text.index("the device caught up") < text.index("resuming transition d1"), text[-3000:]
    device = _stored(work / "farm.db", "sim")
    assert device["clock"] >= (berlin(19) - berlin(5)).total_seconds() + records[5]["exec_device"], device["clock"]
    program, _ = peek(work / "farm.db")
    shift = datetime.fromisoformat(program["calendar"]["epoch"]) - datetime.fromisoformat(killed["calendar"]["epoch"])
    assert abs(shift.total_seconds()) < 60, (killed["calendar"]["epoch"], program["calendar"]["epoch"])


def _stored(db, part):
    """A part of the farm store, read-only (the simulated device's is "sim")."""
    con = sqlite3.connect(f"file:{db}?mode=ro", uri=True, timeout=5)
    try:
        return json.loads(con.execute("SELECT value FROM state WHERE part = ?", (part,)).fetchone()[0])
    finally:
        con.close()


def _bad_app(tmp_path, **schedule):
    data = json.loads((APPS_DIR / "thesis_daily.json").read_text())
    data["Transitions"][3]["Schedule"].update(schedule)          # d3, the look for weeds
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(data))
    return path


@pytest.mark.parametrize("schedule, field, said", [
    ({"time_unit": "fortnightly"}, "time_unit", "unknown 'fortnightly'"),
    ({"end_time": "2026-05-01T09:00:00+02:00"}, "end_time", "before"),
    ({"timezone": "Europe/Atlantis"}, "timezone", "unknown timezone 'Europe/Atlantis'"),
    ({"repeat": 0}, "repeat", "whole number >= 1, not 0"),
])
def test_farm_launch_refuses_a_bad_schedule_at_start_naming_the_transition_and_the_field(
        tmp_path, schedule, field, said):
    env = dict(os.environ, ROS_HOME=str(tmp_path / "ros_home"), ROS_IP="127.0.0.1",
               ROS_MASTER_URI=f"http://127.0.0.1:{free_port()}")
    proc = subprocess.run(["farm_launch", f"work_dir:={tmp_path / 'work'}", "view:=false",
                           f"app:={_bad_app(tmp_path, **schedule)}"], env=env, capture_output=True, text=True,
                          timeout=180, start_new_session=True)
    text = proc.stdout + proc.stderr
    assert proc.returncode != 0, text[-2000:]
    assert f"$.Transitions[3].Schedule.{field} (transition 'd3')" in text and said in text, text[-2000:]
    assert "process[" not in text                 # no node was started


def test_farm_launch_refuses_a_start_time_without_an_offset(tmp_path):
    env = dict(os.environ, ROS_HOME=str(tmp_path / "ros_home"), ROS_IP="127.0.0.1",
               ROS_MASTER_URI=f"http://127.0.0.1:{free_port()}")
    proc = subprocess.run(["farm_launch", f"work_dir:={tmp_path / 'work'}", "view:=false",
                           "start_time:=2026-06-01T05:00"], env=env, capture_output=True, text=True,
                          timeout=180, start_new_session=True)
    text = proc.stdout + proc.stderr
    assert proc.returncode != 0 and "start_time" in text and "no offset" in text, text[-2000:]
    assert "process[" not in text


def _call_ask(env, name, timeout=120):
    """``rosservice call /app_controller/ask`` as soon as the service is there: (success, message)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        proc = subprocess.run(["rosservice", "call", "/app_controller/ask", f"transition: '{name}'"], env=env,
                              capture_output=True, text=True, timeout=60)
        if proc.returncode == 0:
            out = proc.stdout
            return "success: True" in out, out
        time.sleep(0.2)
    raise AssertionError("no /app_controller/ask")


def test_a_run_asked_by_hand_goes_after_the_running_one_an_unknown_one_is_refused(tmp_path):
    work = tmp_path / "ask"
    launch = Launch(tmp_path, "ask", work, f"start_time:={START}", "transitions:=4")
    env = dict(os.environ, ROS_MASTER_URI=launch.master, ROS_IP="127.0.0.1", ROS_HOME=str(tmp_path / "ros_call"))
    try:
        ok, said = _call_ask(env, "d9")
        assert not ok and "no transition 'd9' in the program; it has d0, d1, d2, d3, d4" in said, said
        ok, said = _call_ask(env, "d3")        # while sowing (d0) runs: it goes next
        assert ok, said
    except BaseException:
        launch.stop()
        raise
    assert launch.wait() == 0, launch.text()[-3000:]
    report, records = _records(work)
    assert [(r["name"], r["kind"]) for r in records] == [
        ("d0", "follow-up"), ("d3", "by hand"), ("d4", "follow-up"), ("d1", "scheduled")], records
    # asked during sowing (05:00-05:15), taken as sowing ended; the 07:00 check kept its time
    assert records[1]["started"] == records[1]["due"] or records[1]["started"] >= records[1]["due"]
    assert records[3]["due"] == records[3]["started"] == "2026-06-01T07:00:00+02:00"
