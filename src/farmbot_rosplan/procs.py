"""Child processes: a free port for them, stopping one with its process group, and finding and
killing every process of one ROS launch by its master URI.

The benchmarks, the simulator's broker, the planner adapter and the tests start
children in sessions of their own (``start_new_session=True``: the child's pid
is its group's id), so a stop reaches the child's own children too.
"""
from __future__ import annotations

import os
import signal
import socket
import subprocess
import time
from pathlib import Path
from typing import List, Optional


def free_port(host: str = "127.0.0.1") -> int:
    """A TCP port nobody listens on right now (the kernel's pick)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind((host, 0))
        return s.getsockname()[1]


def signal_group(proc: subprocess.Popen, sig: int) -> None:
    """``sig`` to ``proc``'s process group; a group that is gone already is not an error."""
    try:
        os.killpg(proc.pid, sig)  # the session leader's pid is the group id
    except (ProcessLookupError, PermissionError):
        pass


def stop_process_group(proc: subprocess.Popen, first_signal: int = signal.SIGTERM, timeout: float = 10.0,
                       kill_timeout: Optional[float] = None) -> None:
    """Signal the group, wait, kill: ``first_signal`` to ``proc``'s process group, up to ``timeout``
    seconds for ``proc`` to exit, then SIGKILL to the group and a wait (up to ``kill_timeout``
    seconds, None: as long as it takes) for ``proc``. A ``proc`` that has exited already is left alone.

    SIGINT is roslaunch's Ctrl-C (it shuts its nodes down); SIGTERM a plain process's stop."""
    if proc.poll() is not None:
        return
    signal_group(proc, first_signal)
    try:
        proc.wait(timeout=timeout)
    except subprocess.TimeoutExpired:
        signal_group(proc, signal.SIGKILL)
        proc.wait(timeout=kill_timeout)


def processes_of(master_uri: str) -> List[int]:
    """PIDs of every process of one launch but this one: all carry its ROS_MASTER_URI in their
    environment (roslaunch starts its nodes in sessions of their own, outside its process group)."""
    marker = f"ROS_MASTER_URI={master_uri}".encode()
    pids = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit() and int(entry.name) != os.getpid():
            try:
                if marker in (entry / "environ").read_bytes().split(b"\0"):
                    pids.append(int(entry.name))
            except OSError:
                pass
    return pids


def signal_all(pids: List[int], sig: int) -> None:
    """``sig`` to each of ``pids``; one that is gone already is not an error."""
    for pid in pids:
        try:
            os.kill(pid, sig)
        except ProcessLookupError:
            pass


def freeze_launch(master_uri: str) -> List[int]:
    """SIGSTOP every process of the launch (``processes_of``); their PIDs, for ``signal_all(pids,
    SIGCONT)`` or ``kill_launch``. While frozen, what the launch has written stays what it wrote."""
    pids = processes_of(master_uri)
    signal_all(pids, signal.SIGSTOP)
    return pids


def kill_launch(master_uri: str, rounds: int = 3) -> List[int]:
    """SIGKILL every process of the launch (``processes_of``), each frozen first so that none runs on
    meanwhile; again up to ``rounds`` times (a planner started meanwhile is caught next round).
    Returns the PIDs still there."""
    for _ in range(rounds):
        pids = processes_of(master_uri)
        if not pids:
            return []
        for sig in (signal.SIGSTOP, signal.SIGKILL):
            signal_all(pids, sig)
        time.sleep(0.3)
    return processes_of(master_uri)
