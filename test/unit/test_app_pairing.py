"""app.pairing: dispatch messages and final feedback paired and timed, without ROS."""
import math
import threading

from farmbot_rosplan.app.pairing import ActionPairing
from farmbot_rosplan.dispatch.actions import INFO_DEVICE_SECONDS


def test_an_action_is_timed_from_its_dispatch_to_its_feedback():
    pairing = ActionPairing(time_scale=10.0)
    pairing.begin(None)
    pairing.dispatched(0, "move", ["home", "posa"], at=100.0)
    pairing.finished(0, True, [("note", "x")], at=102.5)
    pairing.dispatched(1, "water_plant", ["posa", "a"], at=103.0)
    pairing.finished(1, False, [(INFO_DEVICE_SECONDS, "7.25"), ("reason", "no water")], at=104.0)
    records, abort = pairing.end(settle=0.0)
    assert abort is None
    move, water = records
    assert (move.action_id, move.name, move.args, move.succeeded) == (0, "move", ("home", "posa"), True)
    assert (move.wall, move.device) == (2.5, 25.0)          # no device seconds: wall x time scale
    assert move.info == (("note", "x"),)
    assert (water.wall, water.device, water.succeeded) == (1.0, 7.25, False)   # the device's own seconds
    assert water.info == (("device_seconds", "7.25"), ("reason", "no water"))


def test_a_feedback_that_overtakes_its_dispatch_message_still_pairs():
    pairing = ActionPairing(time_scale=math.inf)
    pairing.begin(None)
    pairing.finished(3, True, [], at=50.0)
    assert not pairing.settled() and pairing.records == ()
    pairing.dispatched(3, "move", ("a", "b"), at=50.2)
    assert pairing.settled()
    (rec,) = pairing.records
    assert (rec.wall, rec.device) == (0.0, 0.0)               # never negative; infinite scale: the wall time


def test_records_come_back_by_action_id_and_a_new_dispatch_starts_empty():
    pairing = ActionPairing(time_scale=1.0)
    pairing.begin(None)
    for i in (2, 0, 1):
        pairing.dispatched(i, "move", ("a", "b"), at=float(i))
        pairing.finished(i, True, [(INFO_DEVICE_SECONDS, "bad")], at=float(i) + 1)   # unreadable: the wall time
    records, _ = pairing.end(settle=0.0)
    assert [r.action_id for r in records] == [0, 1, 2] and {r.device for r in records} == {1.0}
    assert [r.action_id for r in pairing.records] == [2, 0, 1]   # in the order they completed
    pairing.begin(None)
    assert pairing.records == () and pairing.settled()


def test_the_first_abort_reason_cancels_the_dispatch_once():
    cancels = []
    pairing = ActionPairing(1.0, cancel=lambda: cancels.append(1))
    seen = []

    def after(rec):
        seen.append(rec.action_id)
        return f"maintenance goal violated after {rec.name}" if rec.action_id >= 1 else None

    pairing.begin(after)
    for i, ok in ((0, True), (1, True), (2, False), (3, True)):
        pairing.dispatched(i, f"act{i}", (), at=0.0)
        pairing.finished(i, ok, [], at=1.0)
    records, abort = pairing.end(settle=0.0)
    assert abort == "maintenance goal violated after act1" and cancels == [1]
    assert seen == [0, 1]            # not after a failure, nor after the abort
    assert len(records) == 4


def test_end_waits_for_the_last_feedback():
    pairing = ActionPairing(1.0)
    pairing.begin(None)
    pairing.dispatched(0, "move", ("a", "b"))
    late = threading.Timer(0.05, lambda: pairing.finished(0, True, []))
    late.start()
    records, _ = pairing.end(settle=5.0)
    late.join()
    assert [r.action_id for r in records] == [0]


def test_the_inbox_loses_no_action_behind_a_slow_hook_and_times_each_by_its_arrival():
    # issue 20's farm benchmark: a maintenance check after each action (a KB query of 1,000 goals)
    # held up the subscriber, and the record counted 401 of 1,002 moves; the inbox only queues
    from farmbot_rosplan.app.pairing import PairingInbox

    clock = iter(range(0, 10_000)).__next__          # arrival stamps 0, 1, 2, ...: one per message
    pairing = ActionPairing(time_scale=1.0)
    inbox = PairingInbox(pairing, clock=lambda: float(clock()))
    gate = threading.Event()
    seen = []

    def slow_hook(rec):
        gate.wait(5)                                  # the first action's hook holds the worker
        seen.append(rec.action_id)

    pairing.begin(slow_hook)
    for i in range(300):                              # as fast as the dispatcher sends them
        inbox.dispatched(i, "move", ("a", "b"))
        inbox.finished(i, True, [("move_mm", "10")])
    assert not inbox.drain(0.05)                      # still queued behind the hook: not paired yet
    gate.set()
    assert inbox.drain(10)
    records, abort = pairing.end(settle=0.0)
    assert abort is None and len(records) == 300
    assert seen[-1] == 299 and len(seen) < 300         # once a batch: after the last success of the batch
    assert {r.wall for r in records} == {1.0}          # from the stamps at arrival, not when paired


def test_a_put_off_check_runs_once_for_the_last_success_and_still_aborts():
    cancels, seen = [], []
    pairing = ActionPairing(1.0, cancel=lambda: cancels.append(1))
    pairing.begin(lambda rec: seen.append(rec.action_id) or ("violated" if rec.action_id >= 2 else None))
    for i in range(4):
        pairing.dispatched(i, "move", ("a", "b"), at=float(i), check=False)
    pairing.finished(0, True, [], at=0.5, check=False)
    pairing.finished(1, True, [], at=1.5, check=False)
    assert seen == [] and not pairing.settled()        # a check is owed
    pairing.check_owed()
    assert seen == [1] and cancels == []
    pairing.finished(2, True, [], at=2.5, check=False)
    pairing.finished(3, False, [], at=3.5, check=False)   # a failure owes no check
    pairing.check_owed()
    pairing.check_owed()                                  # nothing owed any more
    assert seen == [1, 2] and cancels == [1] and pairing.settled()
    records, abort = pairing.end(settle=0.0)
    assert abort == "violated" and [r.action_id for r in records] == [0, 1, 2, 3]
