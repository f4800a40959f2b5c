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
