"""The APP controller's dispatch client (ros.app_controller.RosDispatch) and the race behind
``[ERROR] Got a transition callback on a goal handle that we're not tracking`` (issue 25 item 7).

actionlib's SimpleActionClient keeps one goal handle and assigns it only after its ActionClient's
send_goal has published the goal; a status or result of that goal arriving in between (the
dispatcher's action server answers on another thread) is dropped with that error. The fake action
client here delivers the goal's transitions inside send_goal, the order the race produces, so both
clients are checked without a master: the simple one drops them, RosDispatch does not."""
import threading

import pytest

pytest.importorskip("farmbot_rosplan.msg", reason="needs the catkin build (generated messages)")
actionlib = pytest.importorskip("actionlib")
import rospy  # noqa: E402

from farmbot_rosplan.msg import NonBlockingDispatchAction, NonBlockingDispatchResult  # noqa: E402
from farmbot_rosplan.ros import app_controller  # noqa: E402


class EarlyHandle:
    """A goal handle in the given comm state, with the dispatcher's result."""

    def __init__(self, goal_id, state, result):
        self.goal_id, self.state, self.result = goal_id, state, result

    def get_comm_state(self):
        return self.state

    def get_result(self):
        return self.result

    def cancel(self):
        pass

    def __eq__(self, other):
        return isinstance(other, EarlyHandle) and other.goal_id == self.goal_id

    def __ne__(self, other):
        return not self == other

    def __hash__(self):
        return hash(self.goal_id)


class EarlyActionClient:
    """An actionlib.ActionClient whose server answers before send_goal returns: ACTIVE, then DONE."""

    def __init__(self, ns, spec):
        self.sent = 0

    def wait_for_server(self, timeout=None):
        return True

    def send_goal(self, goal, transition_cb=None, feedback_cb=None):
        self.sent += 1
        result = NonBlockingDispatchResult(success=True, goal_achieved=True)
        for state in (actionlib.CommState.ACTIVE, actionlib.CommState.DONE):
            if transition_cb:
                transition_cb(EarlyHandle(self.sent, state, result))
        return EarlyHandle(self.sent, actionlib.CommState.DONE, result)


@pytest.fixture
def errors(monkeypatch):
    said = []
    monkeypatch.setattr(rospy, "logerr", lambda msg, *a, **k: said.append(msg % a if a else msg))
    return said


def test_the_simple_client_drops_a_goal_s_early_transitions(monkeypatch, errors):
    # the cause, in actionlib itself (/usr/lib/python3/dist-packages/actionlib/simple_action_client.py)
    monkeypatch.setattr(actionlib.simple_action_client, "ActionClient", EarlyActionClient)
    client = actionlib.SimpleActionClient("dispatch_plan_action", NonBlockingDispatchAction)
    client.send_goal(None)
    assert errors and all("goal handle that we're not tracking" in e for e in errors)
    assert client.simple_state != actionlib.SimpleGoalState.DONE    # its DONE is lost: a wait would not end


def test_ros_dispatch_sees_every_transition_of_its_goal(monkeypatch, errors):
    monkeypatch.setattr(app_controller.actionlib, "ActionClient", EarlyActionClient)
    monkeypatch.setattr(app_controller.rospy, "Subscriber", lambda *a, **k: None)
    dispatch = app_controller.RosDispatch(time_scale=1.0)
    outcomes = []
    for _ in range(3):              # one client, a goal per transition, as the controller uses it
        worker = threading.Thread(target=lambda: outcomes.append(dispatch.dispatch(None)), daemon=True)
        worker.start()
        worker.join(10)
        assert not worker.is_alive(), "the dispatch waited for a result it had been given"
    assert [(o.success, o.goal_achieved, o.reason) for o in outcomes] == [(True, True, "")] * 3
    assert errors == []
