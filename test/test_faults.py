"""Issue 22: faults a real FarmBot and a shared machine meet, at the launch level (real
farm.launch runs, each with its own master; the simulated FarmBot on the farm's own broker).

- A second launch on the work_dir of a running one is refused before any node starts, naming
  the work_dir and the holder's pid, while the first completes unharmed (its store not moved).
- The farm's broker refuses an anonymous client.
- The simulated FarmBot killed mid-move and booted again 3 s later (at home, no tool), and
  frozen for 60 s (SIGSTOP, SIGCONT): the run notices within seconds, brings the KB into line
  with the device, replans, and completes with the KB agreeing with the device.
"""
import json
import os
import signal
import sqlite3
import subprocess
import time
import xmlrpc.client
from pathlib import Path

import pytest

from farmbot_rosplan import paths
from farmbot_rosplan.procs import free_port
from farmbot_rosplan.store.db import peek
from testdata import fill, tmpfs

ARGS = ["garden:=small", "domain:=classical", "planner:=ff", "planner_time_limit:=10", "seed:=1", "view:=false"]


class Launch:
    def __init__(self, tmp_path, name, work, *extra, command=("roslaunch", "farmbot_rosplan", "farm.launch")):
        self.master = f"http://127.0.0.1:{free_port()}"
        self.env = dict(os.environ, ROS_MASTER_URI=self.master, ROS_IP="127.0.0.1",
                        ROS_HOME=str(tmp_path / f"ros_{name}"))
        self.log = tmp_path / f"{name}.log"
        with open(self.log, "wb") as f:
            self.proc = subprocess.Popen([*command, f"work_dir:={work}", *ARGS,
                                          *extra], env=self.env, stdout=f, stderr=subprocess.STDOUT,
                                         start_new_session=True)

    def text(self):
        return self.log.read_text(errors="replace")

    def wait(self, timeout=300):
        try:
            self.proc.wait(timeout)
        finally:
            self.stop()
        return self.proc.returncode

    def stop(self):
        if self.proc.poll() is None:
            os.killpg(self.proc.pid, signal.SIGINT)
            try:
                self.proc.wait(60)
            except subprocess.TimeoutExpired:
                os.killpg(self.proc.pid, signal.SIGKILL)
                self.proc.wait(30)

    def node_pid(self, name):
        """The pid of node ``name``, asked of the node itself over XML-RPC."""
        master = xmlrpc.client.ServerProxy(self.master)
        code, _, uri = master.lookupNode("/test_faults", name)
        assert code == 1, f"no node {name}"
        code, _, pid = xmlrpc.client.ServerProxy(uri).getPid("/test_faults")
        assert code == 1
        return int(pid)


def _wait_for(what, launch, until, timeout=240):
    deadline = time.monotonic() + timeout
    while not until():
        assert launch.proc.poll() is None, f"roslaunch ended before {what}:\n{launch.text()[-3000:]}"
        assert time.monotonic() < deadline, f"no {what} within {timeout} s:\n{launch.text()[-3000:]}"
        time.sleep(0.1)


def _dispatching(db):
    program, _ = peek(db)
    return bool(program) and program.get("phase") == "dispatching"


def _kb_agrees_with_the_device(db):
    from farmbot_rosplan.farmbot.device_sync import DeviceView, sync_updates
    from farmbot_rosplan.garden import load_garden
    from farmbot_rosplan.kb.items import ItemKind, KnowledgeItem
    con = sqlite3.connect(db)
    parts = {p: json.loads(v) for p, v in con.execute("SELECT part, value FROM state")}
    con.close()
    facts = [KnowledgeItem(ItemKind.FACT, name=a[0], values=tuple(("", v) for v in a[1:])) for a in parts["kb"]["init"]]
    sim = parts["sim"]
    view = DeviceView(tuple(sim["position"]), sim["mounted_tool"] is not None, sim["mounted_tool"])
    agree = sync_updates(view, load_garden("small"), facts)
    return agree.updates == () and agree.notes == (), (agree, sim["position"], sim["mounted_tool"])


def test_a_second_launch_on_a_busy_work_dir_is_refused_while_the_first_completes(tmp_path):
    from farmbot_rosplan.errors import DeviceError
    from farmbot_rosplan.farmbot.client import BrokerConfig, FarmbotClient
    work = tmp_path / "work"
    db = work / "farm.db"
    port = free_port()
    # at time scale 30 the first run lasts long enough for the second launch to meet it
    first = Launch(tmp_path, "first", work, "time_scale:=30", "transitions:=2", f"mqtt_port:={port}")
    try:
        _wait_for("a dispatch", first, lambda: _dispatching(db))
        # the farm's broker admits only the farm's parties
        with pytest.raises(DeviceError, match="refused the login"):
            FarmbotClient(BrokerConfig(port=port)).connect(timeout=10)
        inode = db.stat().st_ino
        second = Launch(tmp_path, "second", work, "time_scale:=inf", "transitions:=2",
                        f"mqtt_port:={free_port()}")
        assert second.wait(120) != 0, second.text()[-3000:]
        kb_pid = first.node_pid("/rosplan_knowledge_base")
        assert f"work_dir {work} is in use by another run (pid {kb_pid} since" in second.text(), second.text()[-3000:]
        assert "process[" not in second.text(), "a node of the second launch was started"
        assert db.stat().st_ino == inode and not Path(f"{db}.old").exists()      # nothing moved aside
        assert first.wait(300) == 0, first.text()[-3000:]
    finally:
        first.stop()
    report = json.loads((work / "report.json").read_text())
    assert report["completed"] and len(report["transitions"]) == 2, report.get("stop_reason")
    assert "VAL" not in first.text() or "rejected" not in first.text()
    # the lock of the ended run is taken over by the next one
    third = Launch(tmp_path, "third", work, "time_scale:=inf", "transitions:=1", f"mqtt_port:={free_port()}")
    assert third.wait(300) == 0, third.text()[-3000:]
    assert json.loads((work / "report.json").read_text())["completed"]


def _restart_sim(launch, tmp_path):
    """A new farmbot_sim process with the node's parameters (still on the master): a reboot."""
    log = open(tmp_path / "sim2.log", "wb")
    return subprocess.Popen([str(paths.PACKAGE_ROOT / "scripts" / "farmbot_sim_node"), "__name:=farmbot_sim"],
                            env=launch.env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True)


def _busy(launch, port):
    """A client (the farm's client party) that waits until the device moves."""
    from farm_broker import client_config
    from farmbot_rosplan.farmbot.client import FarmbotClient
    client = FarmbotClient(client_config(launch.master, port), request_timeout=30).connect(timeout=30)
    return client


def _wait_busy(client, launch, timeout=120):
    _wait_for("a move", launch,
              lambda: (client.status() or {}).get("informational_settings", {}).get("busy"), timeout)


@pytest.mark.parametrize("fault", ["reboot", "freeze"])
def test_a_device_rebooted_or_frozen_mid_move_is_noticed_and_the_run_completes(tmp_path, fault):
    work = tmp_path / "work"
    db = work / "farm.db"
    port = free_port()
    launch = Launch(tmp_path, fault, work, "time_scale:=20", "transitions:=1", f"mqtt_port:={port}")
    restarted = None
    try:
        _wait_for("a dispatch", launch, lambda: _dispatching(db))
        watcher = _busy(launch, port)
        try:
            _wait_busy(watcher, launch)
            time.sleep(0.3)
            pid = launch.node_pid("/farmbot_sim")
            if fault == "reboot":
                os.kill(pid, signal.SIGKILL)
                time.sleep(3)
                restarted = _restart_sim(launch, tmp_path)
            else:
                os.kill(pid, signal.SIGSTOP)
                time.sleep(60)
                os.kill(pid, signal.SIGCONT)
        finally:
            watcher.close()
        assert launch.wait(400) == 0, launch.text()[-4000:]
    finally:
        launch.stop()
        if restarted is not None and restarted.poll() is None:
            restarted.terminate()
            restarted.wait(30)
    text = launch.text()
    if fault == "reboot":
        assert "it rebooted (uptime" in text, text[-4000:]
    else:
        assert "it has answered no ping for" in text, text[-4000:]
    assert "the device is back (after" in text, text[-4000:]
    assert "a broker or device fault: replanning" in text, text[-4000:]
    report = json.loads((work / "report.json").read_text())
    assert report["completed"] and report["transitions"][0]["succeeded"], report.get("stop_reason")
    agree, detail = _kb_agrees_with_the_device(db)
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
    first = Launch(tmp_path, "good", work, "time_scale:=inf", "transitions:=1", f"mqtt_port:={free_port()}")
    assert first.wait(300) == 0, first.text()[-3000:]
    good = (work / "report.json").read_bytes()
    assert json.loads(good)["completed"]
    second = Launch(tmp_path, "full", work, "time_scale:=inf", "transitions:=3", f"mqtt_port:={free_port()}")
    try:
        _wait_for("a dispatch", second, lambda: _dispatching(work / "farm.db"))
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
    launch = Launch(tmp_path, "kb_dies", work, "transitions:=0", command=("farm_launch",))
    try:
        _wait_for("a dispatch", launch, lambda: _dispatching(work / "farm.db"))
        os.kill(launch.node_pid("/rosplan_knowledge_base"), signal.SIGKILL)
        assert launch.wait(150) != 0, launch.text()[-3000:]
        last = launch.text().strip().splitlines()[-1]
        assert last.startswith("farm_launch: failed") and "required node(s) died: rosplan_knowledge_base" in last, \
            launch.text()[-3000:]
    finally:
        launch.stop()
