"""Issue 12, item 15: SIGINT during a stuck dispatch ends the run in a few seconds.
A real roslaunch (its own master) of the planning system and the APP controller
with no action interface: the first action never answers. After SIGINT every
node must exit without roslaunch escalating to SIGTERM/SIGKILL, no replan may
be spent, and the written report must say the run was stopped."""
import json
import os
import signal
import subprocess
import time
from pathlib import Path

from farmbot_rosplan.procs import free_port, stop_process_group

LAUNCH = Path(__file__).parent / "rostest" / "data" / "stuck_dispatch.launch"


def test_sigint_during_a_stuck_dispatch_stops_the_run_cleanly(tmp_path):
    work = tmp_path / "work"
    env = dict(os.environ, ROS_HOME=str(tmp_path / "ros_home"), ROS_IP="127.0.0.1",
               ROS_MASTER_URI=f"http://127.0.0.1:{free_port()}")
    out = tmp_path / "stdout.log"
    with open(out, "wb") as f:
        proc = subprocess.Popen(["roslaunch", str(LAUNCH), f"work:={work}"], env=env, stdout=f,
                                stderr=subprocess.STDOUT, start_new_session=True)
    try:
        deadline = time.monotonic() + 180
        while "dispatching plan" not in out.read_text(errors="replace"):
            assert proc.poll() is None, f"roslaunch ended early:\n{out.read_text()[-3000:]}"
            assert time.monotonic() < deadline, f"no dispatch started:\n{out.read_text()[-3000:]}"
            time.sleep(0.5)
        time.sleep(2.0)                                     # stuck on the first action
        start = time.monotonic()
        os.killpg(proc.pid, signal.SIGINT)                 # Ctrl-C: the terminal signals the whole group
        proc.wait(60)
        took = time.monotonic() - start
    finally:
        stop_process_group(proc, signal.SIGKILL, timeout=30)
    text = out.read_text(errors="replace")
    assert "escalating to SIGTERM" not in text and "escalating to SIGKILL" not in text, text[-3000:]
    assert took < 15, f"the run took {took:.1f} s to stop"
    assert "replanning" not in text and "no plan found" not in text, text[-3000:]
    report = json.loads((work / "report.json").read_text())
    assert report["completed"] is False
    assert "stopped by a shutdown" in report["stop_reason"], report["stop_reason"]
