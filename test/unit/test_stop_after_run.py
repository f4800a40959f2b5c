"""ros.common.StopAfterRun without a master: a SIGINT/SIGTERM waits while the APP run is busy, at
most its limit, then shuts the node down; with no run it shuts down at once (issue 13 item 3)."""
import os
import signal
import threading
import time

import pytest

pytest.importorskip("rospy")
from farmbot_rosplan.ros import common  # noqa: E402


@pytest.fixture
def shutdowns(monkeypatch):
    calls = []
    monkeypatch.setattr(common.rospy, "signal_shutdown", calls.append)
    monkeypatch.setattr(common.rospy, "loginfo", lambda *args: None)
    monkeypatch.setattr(common.rospy, "get_name", lambda: "/node")
    saved = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    yield calls
    for s, handler in saved.items():
        signal.signal(s, handler)


def _wait(calls, seconds=5.0):
    deadline = time.monotonic() + seconds
    while not calls and time.monotonic() < deadline:
        time.sleep(0.01)
    return calls


def test_the_node_stays_up_while_the_run_is_busy_then_shuts_down(shutdowns):
    busy, signalled = threading.Event(), []
    busy.set()
    stopper = common.StopAfterRun(lambda: signalled.append(1), busy=busy.is_set, limit=lambda: 30.0).install()
    os.kill(os.getpid(), signal.SIGTERM)
    time.sleep(0.3)
    assert stopper.signal_name == "SIGTERM" and signalled == [1] and shutdowns == []
    busy.clear()                                       # the controller has written its report
    assert _wait(shutdowns) == ["SIGTERM after the APP run stopped"]


def test_the_wait_is_bounded_and_a_second_signal_ends_it(shutdowns):
    common.StopAfterRun(busy=lambda: True, limit=lambda: 0.2).install()
    os.kill(os.getpid(), signal.SIGINT)
    assert _wait(shutdowns) == ["SIGINT, the APP run did not stop in time"]
    shutdowns.clear()
    busy = threading.Event()
    busy.set()
    stopper = common.StopAfterRun(busy=busy.is_set, limit=lambda: 30.0).install()
    os.kill(os.getpid(), signal.SIGINT)
    os.kill(os.getpid(), signal.SIGINT)
    assert _wait(shutdowns) == ["second SIGINT"] and stopper.signal_name == "SIGINT"
    busy.clear()                     # let the first signal's thread end while rospy is still patched
    deadline = time.monotonic() + 5
    while len(shutdowns) < 2 and time.monotonic() < deadline:
        time.sleep(0.01)
    assert len(shutdowns) == 2


def test_with_no_run_going_a_signal_shuts_down_at_once(shutdowns):
    common.StopAfterRun(busy=lambda: False).install()
    start = time.monotonic()
    os.kill(os.getpid(), signal.SIGINT)
    assert _wait(shutdowns) == ["SIGINT"] and time.monotonic() - start < 1.0
