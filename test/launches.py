"""Real farm.launch runs for the launch-level tests (test/test_*.py): each launch has its own master
on a free port, its own ROS_HOME and its own log file, and is stopped by its process group; what
outlives the group (roslaunch starts its nodes in sessions of their own) is found by the master URI
in its environment and killed. Also what those tests read of a run: the store's parts and whether
the KB it holds agrees with the simulated device.

A helper module, not a test (test/conftest.py puts this directory on sys.path)."""
import json
import os
import signal
import sqlite3
import subprocess
import time
import xmlrpc.client
from pathlib import Path
from typing import Callable, Dict, List, Sequence

from farmbot_rosplan.procs import free_port, freeze_launch, kill_launch, signal_all
from farmbot_rosplan.store.db import peek

FARM_LAUNCH = ("roslaunch", "farmbot_rosplan", "farm.launch")


def ros_env(tmp_path: Path, name: str) -> Dict[str, str]:
    """The environment of one launch: a master of its own on a free port, ROS_HOME under tmp_path."""
    return dict(os.environ, ROS_MASTER_URI=f"http://127.0.0.1:{free_port()}", ROS_IP="127.0.0.1",
                ROS_HOME=str(tmp_path / f"ros_{name}"))


def kill_all(master_uri: str) -> None:
    """SIGKILL every process of the launch, frozen first so that none runs on meanwhile."""
    assert not kill_launch(master_uri), "processes of the launch survived SIGKILL"


def kill_when(launch: "Launch", db: Path, wanted: Callable[[dict, int], bool], what: str,
              timeout: float = 240) -> dict:
    """SIGKILL the whole launch once its stored program (``peek(db)``: the program, transitions done)
    is ``wanted``; the program it was killed in. The launch is frozen and its store read again
    before the kill, so the kill lands in the state seen: at time_scale inf a transition can end
    between one read and a kill that only looks for the launch's processes (thawed if it has)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        assert launch.proc.poll() is None, f"the launch ended before the kill:\n{launch.tail()}"
        program, done = peek(db)
        if program and wanted(program, done):
            pids = freeze_launch(launch.master)
            program, done = peek(db)
            if program and wanted(program, done):
                kill_all(launch.master)
                launch.proc.wait(10)
                return program
            signal_all(pids, signal.SIGCONT)
        time.sleep(0.01)
    raise AssertionError(f"never {what}:\n{launch.tail()}")


class Launch:
    """``command`` (farm.launch by default) with ``work_dir:=work``, then ``args``, started at once;
    its output (stdout and stderr) goes to ``tmp_path/NAME.log``."""

    def __init__(self, tmp_path: Path, name: str, work: Path, *args: str, command: Sequence[str] = FARM_LAUNCH):
        self.env = ros_env(tmp_path, name)
        self.master = self.env["ROS_MASTER_URI"]
        self.log = tmp_path / f"{name}.log"
        with open(self.log, "wb") as f:
            self.proc = subprocess.Popen([*command, f"work_dir:={work}", *args], env=self.env, stdout=f,
                                         stderr=subprocess.STDOUT, start_new_session=True)

    def text(self) -> str:
        return self.log.read_text(errors="replace")

    def tail(self, n: int = 3000) -> str:
        return self.text()[-n:]

    def wait(self, timeout: float = 300) -> int:
        """roslaunch's exit status, within ``timeout`` s (then stopped; the wait's TimeoutExpired raised)."""
        try:
            self.proc.wait(timeout)
        finally:
            self.stop()
        return self.proc.returncode

    def stop(self) -> None:
        """Ctrl-C (SIGINT to roslaunch's group), up to 60 s, then every process of the launch killed."""
        if self.proc.poll() is None:
            os.killpg(self.proc.pid, signal.SIGINT)
            try:
                self.proc.wait(60)
            except subprocess.TimeoutExpired:
                pass
        kill_all(self.master)
        if self.proc.poll() is None:
            self.proc.wait(30)

    def node_pid(self, name: str) -> int:
        """The pid of node ``name``, asked of the node itself over XML-RPC."""
        master = xmlrpc.client.ServerProxy(self.master)
        code, _, uri = master.lookupNode("/launch_test", name)
        assert code == 1, f"no node {name}"
        code, _, pid = xmlrpc.client.ServerProxy(uri).getPid("/launch_test")
        assert code == 1
        return int(pid)

    def wait_for(self, what: str, until: Callable[[], object], timeout: float = 240, poll: float = 0.1) -> None:
        """Polls ``until()`` every ``poll`` s while roslaunch runs; fails naming ``what`` if roslaunch
        ends first or ``timeout`` s pass."""
        deadline = time.monotonic() + timeout
        while not until():
            assert self.proc.poll() is None, f"roslaunch ended before {what}:\n{self.tail()}"
            assert time.monotonic() < deadline, f"no {what} within {timeout:g} s:\n{self.tail()}"
            time.sleep(poll)


def phase(db: Path) -> str:
    """The stored program's phase ('planning', 'dispatching', ...), '' before there is one."""
    program, _ = peek(db)
    return (program or {}).get("phase", "")


def stored_parts(db: Path) -> Dict[str, object]:
    """Every part of the store's state table (kb, sim, program, device, ...), decoded."""
    con = sqlite3.connect(db)
    try:
        return {p: json.loads(v) for p, v in con.execute("SELECT part, value FROM state")}
    finally:
        con.close()


def kb_facts(parts: Dict[str, object]) -> List[List[str]]:
    """The stored KB's facts, each ``[predicate, arg, ...]``: from a part of its own per predicate
    (store.parts.FACTS + name, as the KB saves them), or from part ``kb`` of a store written before."""
    from farmbot_rosplan.store.parts import FACTS
    if "init" in parts["kb"]:
        return [list(a) for a in parts["kb"]["init"]]
    return [[name[len(FACTS):], *args] for name, part in sorted(parts.items()) if name.startswith(FACTS)
            for args in part["init"]]


def kb_agrees_with_the_device(parts: Dict[str, object], garden: str = "small"):
    """(whether the stored KB's facts agree with the stored simulated device, what disagrees)."""
    from farmbot_rosplan.farmbot.device_sync import DeviceView, sync_updates
    from farmbot_rosplan.garden import load_garden
    from farmbot_rosplan.kb.items import ItemKind, KnowledgeItem
    facts = [KnowledgeItem(ItemKind.FACT, name=a[0], values=tuple(("", v) for v in a[1:])) for a in kb_facts(parts)]
    sim = parts["sim"]
    view = DeviceView(tuple(sim["position"]), sim["mounted_tool"] is not None, sim["mounted_tool"])
    agree = sync_updates(view, load_garden(garden), facts)
    return agree.updates == () and agree.notes == (), (agree, sim["position"], sim["mounted_tool"])
