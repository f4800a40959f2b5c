"""Issue 13 item 3: SIGINT stops the run after the action in progress. A real farm.launch (its own
master, the simulated FarmBot on a real broker) at time scale 0.5, so that the first move takes
seconds; SIGINT to roslaunch's group while the gantry moves. The move must finish (its effect in the
stored KB, the gantry where the KB says, its record in the report's interrupted transition), no
further action may be dispatched, the transition stays pending for a resume, and every node exits
within 15 s without roslaunch escalating."""
import json
import os
import re
import signal
import sqlite3
import subprocess
import time

from farmbot_rosplan.procs import free_port
from launches import kb_agrees_with_the_device, kb_facts, ros_env, stored_parts

ARGS = ["garden:=small", "domain:=classical", "planner:=ff", "planner_time_limit:=10", "time_scale:=0.5",
        "seed:=1", "transitions:=2", "view:=false"]


def _phase(db):
    try:
        con = sqlite3.connect(f"file:{db}?mode=ro", uri=True, timeout=5)
        try:
            row = con.execute("SELECT value FROM state WHERE part = 'program'").fetchone()
        finally:
            con.close()
    except sqlite3.Error:
        return None
    return json.loads(row[0]).get("phase") if row else None


def test_sigint_during_a_move_stops_after_it(tmp_path):
    from farmbot_rosplan.farmbot.client import FarmbotClient
    work, port = tmp_path / "work", free_port()
    db = work / "farm.db"
    env = ros_env(tmp_path, "home")
    out = tmp_path / "stdout.log"
    with open(out, "wb") as f:
        proc = subprocess.Popen(["roslaunch", "farmbot_rosplan", "farm.launch", f"work_dir:={work}",
                                 f"mqtt_port:={port}", *ARGS], env=env, stdout=f, stderr=subprocess.STDOUT,
                                start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        while _phase(db) != "dispatching":
            assert proc.poll() is None, f"roslaunch ended early:\n{out.read_text()[-3000:]}"
            assert time.monotonic() < deadline, f"no dispatch began:\n{out.read_text()[-3000:]}"
            time.sleep(0.05)
        from farm_broker import client_config     # the farm's broker admits only its parties
        with FarmbotClient(client_config(env["ROS_MASTER_URI"], port), request_timeout=30).connect(timeout=30) as client:
            while not (client.status() or {}).get("informational_settings", {}).get("busy"):
                assert time.monotonic() < deadline, "the device never moved"
                time.sleep(0.02)
        time.sleep(0.5)                                     # well into the first move
        start = time.monotonic()
        os.killpg(proc.pid, signal.SIGINT)                 # Ctrl-C
        proc.wait(60)
        took = time.monotonic() - start
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(30)
    text = out.read_text(errors="replace")
    print(f"stopped {took:.1f} s after SIGINT")
    assert "escalating to SIGTERM" not in text and "escalating to SIGKILL" not in text, text[-3000:]
    assert took < 15, f"the run took {took:.1f} s to stop"
    done = re.findall(r"action \[(\d+)\] \((\S+) (\S+) (\S+)\) succeeded", text)
    assert [d[:2] for d in done] == [("0", "move")], done       # the move finished, and nothing after it
    assert "cancelled before action [1]" in text, text[-3000:]  # the next action was never dispatched
    report = json.loads((work / "report.json").read_text())
    assert not report["completed"] and "stopped by a shutdown (SIGINT)" in report["stop_reason"], report
    assert report["transitions"] == [] and report["interrupted"]["actions"] == {"move": 1}, report["interrupted"]
    parts = stored_parts(db)
    assert parts["program"]["pending"] == report["interrupted"]["name"] and parts["program"]["phase"] == "dispatching"
    target = done[0][3]
    at = [a[1] for a in kb_facts(parts) if a[0] == "farmbot-at"]
    assert at == [target], at                                   # the move's effect is in the stored KB
    # and the device is where the KB says: the move ended before the nodes did
    agree, detail = kb_agrees_with_the_device(parts)
    assert agree, detail
