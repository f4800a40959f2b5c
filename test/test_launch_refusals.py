"""Issue 12, items 6 and 10 at the launch level: farm.launch with a garden whose names are
not PDDL names stops before any node starts, naming the file and the field (it used to
start every node, lose the KB, and end 65 s later with exit code 0); planner:=warp ends
the run at once with the known planners listed.

Issues 19, 24.1 and 25.1-3: every argument is checked before any node starts (farm.launch's
``prepare_world --what check``, launchcheck): a value no node reads, an unknown planner, a
planner that cannot read the domain, sim:=false without credentials and (farm_launch, and
plain roslaunch through its command line) a misspelt argument end roslaunch non-zero with one
line naming the argument, and no process started. farm_launch's exit status is the run's:
0 for a completed run or a stop asked for with transitions:=0, non-zero otherwise, with the
reason as the last line."""
import json
import os
import re
import signal
import subprocess
import time
from pathlib import Path

import pytest

from farmbot_rosplan import paths
from farmbot_rosplan.procs import free_port, stop_process_group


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


def _launch(tmp_path, *args, command=("roslaunch", "farmbot_rosplan", "farm.launch"), timeout=120, env=None):
    proc = subprocess.run([*command, f"work_dir:={tmp_path / 'work'}", "view:=false", *args],
                          env=env or _env(tmp_path), capture_output=True, text=True, timeout=timeout,
                          start_new_session=True)
    return proc, proc.stdout + proc.stderr


KNOWN = "the known planners are lama, lama-first, ff"


# planner:=warp used to start every node and end with the reason in report.json (exit 0); it is now
# refused before any node starts, so no report is written (the assertion on report.json is replaced)
def test_an_unknown_planner_ends_farm_launch_with_the_known_ones(tmp_path):
    proc, text = _launch(tmp_path, "planner:=warp")
    assert proc.returncode != 0, text[-2000:]
    assert "farm.launch: planner:=warp is not a planner; " in text and KNOWN in text, text[-2000:]
    assert "process[" not in text and not (tmp_path / "work" / "report.json").exists()


def test_farm_launch_exits_non_zero_on_an_unknown_planner_with_the_reason_last(tmp_path):
    proc, text = _launch(tmp_path, "planner:=warp", command=("farm_launch",))
    assert proc.returncode != 0, text[-2000:]
    last = proc.stderr.strip().splitlines()[-1]
    assert last.startswith("farm.launch: planner:=warp is not a planner; ") and KNOWN in last, text[-2000:]
    assert "process[" not in text


# Each launch gathers several refusals (the check reports every bad argument, one line each), so
# that the eleven cases cost three launches.
REFUSED = {
    ("time_scale:=fast", "transitions:=-1", "planner_time_limit:=0", "stop_grace:=soon", "log_max_mb:=big",
     "resume:=maybe", "planner:=FF", "fallback_planner:=ff", "transitons:=3"): (
        "farm.launch: time_scale:=fast is not a time scale",
        "farm.launch: transitions:=-1 is not an integer >= 0",
        "farm.launch: planner_time_limit:=0 is not a number > 0",
        "farm.launch: stop_grace:=soon is not a number >= 0",
        "farm.launch: log_max_mb:=big is not a number > 0",
        "farm.launch: resume:=maybe is not a boolean",
        "farm.launch: planner:=FF is not a planner; did you mean planner:=ff?",
        "farm.launch: fallback_planner:=ff cannot read the cost domain",
        "farm.launch: transitons:= is not an argument of farm.launch; did you mean transitions:=?"),
    ("planner:=ff", "sim:=false"): (
        "farm.launch: planner:=ff cannot read the cost domain (ff does not read :action-costs); use domain:=classical",
        "farm.launch: sim:=false needs a real FarmBot's credentials: no FarmBot credentials"),
}


@pytest.mark.parametrize("args", list(REFUSED), ids=["values-names", "planner-domain-credentials"])
def test_an_argument_no_node_would_accept_is_refused_before_any_node(tmp_path, args):
    _refused(tmp_path, args, REFUSED[args], ("roslaunch", "farmbot_rosplan", "farm.launch"))


def test_farm_launch_refuses_them_too_with_the_reason_last(tmp_path):
    _refused(tmp_path, ("time_scale:=fast", "planner:=ff"), ("farm.launch: time_scale:=fast is not a time scale",
                                                            "farm.launch: planner:=ff cannot read the cost domain"),
             ("farm_launch",))
    # an undeclared name: refused by farm_launch itself, before roslaunch starts
    _refused(tmp_path, ("transitons:=3",), ("farm.launch: transitons:= is not an argument of farm.launch; "
                                            "did you mean transitions:=?",), ("farm_launch",))


def _refused(tmp_path, args, lines, command):
    env = {k: v for k, v in _env(tmp_path).items() if not k.startswith("FARMBOT_")}
    proc, text = _launch(tmp_path, *args, command=command, env=env)
    assert proc.returncode != 0, text[-2000:]
    for line in lines:
        assert line in text, (line, text[-3000:])
        if command == ("farm_launch",):
            assert line in proc.stderr.strip().splitlines()[-1], text[-2000:]
    assert "process[" not in text, text[-2000:]              # no node was started


def test_event_time_is_read_by_every_node_and_a_completed_run_exits_zero(tmp_path):
    # time_scale:=event used to kill the APP controller at start ("could not convert string to float");
    # no planner given: the cost domain's default is lama-first (issue 24.2, README "Which planner by default")
    proc, text = _launch(tmp_path, "transitions:=1", "time_scale:=event", command=("farm_launch",), timeout=300)
    report = json.loads((tmp_path / "work" / "report.json").read_text())
    assert proc.returncode == 0, text[-3000:]
    assert report["completed"] is True and report["transition_count"] == 1, report["stop_reason"]
    assert report["transitions"][0]["planner"] == "lama-first", report["transitions"][0]
    assert proc.stderr.strip().splitlines()[-1].startswith("farm_launch: completed: 1 transition(s)"), text[-2000:]


def test_a_stop_asked_for_with_no_transition_limit_exits_zero(tmp_path):
    """transitions:=0 runs until stopped: Ctrl-C is the run doing what it was asked."""
    out = tmp_path / "out.log"
    with open(out, "wb") as f:
        proc = subprocess.Popen(["farm_launch", f"work_dir:={tmp_path / 'work'}", "view:=false", "transitions:=0",
                                 "planner:=lama-first"], env=_env(tmp_path), stdout=f, stderr=subprocess.STDOUT,
                                start_new_session=True)
    try:
        deadline = time.monotonic() + 240
        while not re.search(r"\]: \[ *\d+\] d\d", out.read_text(errors="replace")):   # a transition's progress line
            assert proc.poll() is None, out.read_text()[-3000:]
            assert time.monotonic() < deadline, out.read_text()[-3000:]
            time.sleep(0.5)
        os.killpg(proc.pid, signal.SIGINT)                        # Ctrl-C in the terminal
        code = proc.wait(90)
    finally:
        stop_process_group(proc, signal.SIGKILL, timeout=30)
    text = out.read_text(errors="replace")
    assert code == 0, text[-3000:]
    assert text.strip().splitlines()[-1].startswith("farm_launch: stopped as asked after "), text[-2000:]
