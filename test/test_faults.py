"""Issue 22: faults a real FarmBot and a shared machine meet, at the launch level (real
farm.launch runs, each with its own master; the simulated FarmBot on the farm's own broker).

- A second launch on the work_dir of a running one is refused before any node starts, naming
  the work_dir and the holder's pid, while the first completes unharmed (its store not moved).
- The farm's broker refuses an anonymous client.
- The simulated FarmBot killed mid-move and booted again 3 s later (at home, no tool), then, in
  the same run, frozen mid-move for FREEZE s (SIGSTOP, SIGCONT): each time the run notices within
  seconds, brings the KB into line with the device, replans, and completes with the KB agreeing
  with the device. Both faults share one launch (the tests of each read its log).
"""
import json
import os
import signal
import subprocess
import time
from pathlib import Path

import pytest

from farmbot_rosplan import paths
from farmbot_rosplan.procs import free_port
from launches import Launch, kb_agrees_with_the_device, phase, stored_parts
from testdata import fill, tmpfs

ARGS = ["garden:=small", "domain:=classical", "planner:=ff", "planner_time_limit:=10", "seed:=1", "view:=false"]
# The device frozen as issue 22 met it: long enough for the broker to drop its connection, so that it
# reconnects when it runs again (at 60 s the simulator said so; at 50 s it kept its connection), far
# past the health watch's 10 s silence_limit (farmbot.client)
FREEZE = 60


def _launch(tmp_path, name, work, *extra, command=("roslaunch", "farmbot_rosplan", "farm.launch")):
    return Launch(tmp_path, name, work, *ARGS, *extra, command=command)


def _dispatching(db):
    return phase(db) == "dispatching"


def test_a_second_launch_on_a_busy_work_dir_is_refused_while_the_first_completes(tmp_path):
    from farmbot_rosplan.errors import DeviceError
    from farmbot_rosplan.farmbot.client import BrokerConfig, FarmbotClient
    work = tmp_path / "work"
    db = work / "farm.db"
    port = free_port()
    # at time scale 30 the first run lasts long enough for the second launch to meet it
    first = _launch(tmp_path, "first", work, "time_scale:=30", "transitions:=2", f"mqtt_port:={port}")
    try:
        first.wait_for("a dispatch", lambda: _dispatching(db))
        # the farm's broker admits only the farm's parties
        with pytest.raises(DeviceError, match="refused the login"):
            FarmbotClient(BrokerConfig(port=port)).connect(timeout=10)
        inode = db.stat().st_ino
        second = _launch(tmp_path, "second", work, "time_scale:=inf", "transitions:=2", f"mqtt_port:={free_port()}")
        assert second.wait(120) != 0, second.tail()
        kb_pid = first.node_pid("/rosplan_knowledge_base")
        assert f"work_dir {work} is in use by another run (pid {kb_pid} since" in second.text(), second.tail()
        assert "process[" not in second.text(), "a node of the second launch was started"
        assert db.stat().st_ino == inode and not Path(f"{db}.old").exists()      # nothing moved aside
        assert first.wait(300) == 0, first.tail()
    finally:
        first.stop()
    report = json.loads((work / "report.json").read_text())
    assert report["completed"] and len(report["transitions"]) == 2, report.get("stop_reason")
    assert "VAL" not in first.text() or "rejected" not in first.text()
    # the lock of the ended run is taken over by the next one
    third = _launch(tmp_path, "third", work, "time_scale:=inf", "transitions:=1", f"mqtt_port:={free_port()}")
    assert third.wait(300) == 0, third.tail()
    assert json.loads((work / "report.json").read_text())["completed"]


def _restart_sim(launch, tmp_path):
    """A new farmbot_sim process with the node's parameters (still on the master): a reboot."""
    log = open(tmp_path / "sim2.log", "wb")
    return subprocess.Popen([str(paths.PACKAGE_ROOT / "scripts" / "farmbot_sim_node"), "__name:=farmbot_sim"],
                            env=launch.env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)


def _moving(client):
    return (client.status() or {}).get("informational_settings", {}).get("busy")


FAULT = "a broker or device fault: replanning"


@pytest.fixture(scope="module")
def faulted(tmp_path_factory):
    """One run of one transition at time scale 20: the device SIGKILLed during its first move and
    booted again 3 s later; once the run has replanned, frozen FREEZE s during a move of the new
    plan. Yields (the launch's log, its work_dir, roslaunch's exit status)."""
    from farm_broker import client_config
    from farmbot_rosplan.farmbot.client import FarmbotClient
    tmp_path = tmp_path_factory.mktemp("faults")
    work = tmp_path / "work"
    db = work / "farm.db"
    port = free_port()
    launch = _launch(tmp_path, "faults", work, "time_scale:=20", "transitions:=1", f"mqtt_port:={port}")
    restarted = None
    try:
        launch.wait_for("a dispatch", lambda: _dispatching(db))
        # a client (the farm's client party) that sees when the device moves
        watcher = FarmbotClient(client_config(launch.master, port), request_timeout=30).connect(timeout=30)
        try:
            launch.wait_for("a move", lambda: _moving(watcher), timeout=120)
            time.sleep(0.3)
            os.kill(launch.node_pid("/farmbot_sim"), signal.SIGKILL)
            time.sleep(3)
            restarted = _restart_sim(launch, tmp_path)
            # the rebooted device reported itself idle before the run replanned, so the next busy
            # status is a move of the new plan
            launch.wait_for("a replan after the reboot", lambda: FAULT in launch.text())
            launch.wait_for("a move of the new plan", lambda: _moving(watcher), timeout=120)
            time.sleep(0.3)
            pid = launch.node_pid("/farmbot_sim")
            os.kill(pid, signal.SIGSTOP)
            time.sleep(FREEZE)
            os.kill(pid, signal.SIGCONT)
        finally:
            watcher.close()
        code = launch.wait(400)
    finally:
        launch.stop()
        if restarted is not None and restarted.poll() is None:
            restarted.terminate()
            restarted.wait(30)
    yield launch.text(), work, code


def _noticed(text, sign):
    """The part of the log from the first line with ``sign`` (the fault as noticed) on, which must say
    the device is back and that the run replans."""
    assert sign in text, text[-4000:]
    after = text[text.index(sign):]
    assert "the device is back (after" in after, after[-4000:]
    assert FAULT in after, after[-4000:]
    return after


def test_a_device_rebooted_mid_move_is_noticed(faulted):
    text, _, _ = faulted
    _noticed(text, "it rebooted (uptime")


def test_a_device_frozen_mid_move_is_noticed(faulted):
    text, _, _ = faulted
    assert FAULT in text, text[-4000:]
    # the freeze is the run's second fault: noticed after the reboot's replan
    _noticed(text[text.index(FAULT) + len(FAULT):], "it has answered no ping for")


def test_after_both_faults_the_run_completes_with_the_kb_agreeing_with_the_device(faulted):
    text, work, code = faulted
    assert code == 0, text[-4000:]
    report = json.loads((work / "report.json").read_text())
    assert report["completed"] and report["transitions"][0]["succeeded"], report.get("stop_reason")
    agree, detail = kb_agrees_with_the_device(stored_parts(work / "farm.db"))
    assert agree, detail


@pytest.fixture
def small_disk(tmp_path):
    """A 64 MB tmpfs (needs root), unmounted at the end."""
    if os.geteuid() != 0:
        pytest.skip("mounting a tmpfs needs root")
    with tmpfs(tmp_path / "disk", "64m") as disk:
        yield disk


def test_a_full_disk_keeps_the_last_good_report_and_says_disk_full(tmp_path, small_disk):
    work = small_disk / "work"
    first = _launch(tmp_path, "good", work, "time_scale:=inf", "transitions:=1", f"mqtt_port:={free_port()}")
    assert first.wait(300) == 0, first.tail()
    good = (work / "report.json").read_bytes()
    assert json.loads(good)["completed"]
    second = _launch(tmp_path, "full", work, "time_scale:=inf", "transitions:=3", f"mqtt_port:={free_port()}")
    try:
        second.wait_for("a dispatch", lambda: _dispatching(work / "farm.db"))
        fill(small_disk)
        second.wait(300)
    finally:
        second.stop()
    text = second.text()
    assert "disk full" in text, text[-4000:]
    assert (work / "report.json").read_bytes() == good          # the last good report, whole
    assert not [p.name for p in work.iterdir() if p.name.startswith(".report.json.")]   # no temporary left


def test_a_required_node_that_dies_ends_the_run_non_zero_naming_it(tmp_path):
    """Every node the run needs is required (issue 22): the KB killed mid-run ends the launch at
    once, and farm_launch's last line names it, even for a run without end (transitions:=0),
    whose shutdown would otherwise read as the user's Ctrl-C."""
    work = tmp_path / "work"
    launch = _launch(tmp_path, "kb_dies", work, "transitions:=0", command=("farm_launch",))
    try:
        launch.wait_for("a dispatch", lambda: _dispatching(work / "farm.db"))
        os.kill(launch.node_pid("/rosplan_knowledge_base"), signal.SIGKILL)
        assert launch.wait(150) != 0, launch.tail()
        last = launch.text().strip().splitlines()[-1]
        assert last.startswith("farm_launch: failed") and "required node(s) died: rosplan_knowledge_base" in last, \
            launch.tail()
    finally:
        launch.stop()
