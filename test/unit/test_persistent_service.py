"""ros.common.PersistentService without a master: a dropped connection (rospy raises
ServiceException, which is no ROSException) reopens the proxy; a handler's error is final."""
import pytest
import rospy

from farmbot_rosplan.ros import common


class FakeProxy:
    opened = []

    def __init__(self, name, srv_type, persistent=False):
        self.closed = False
        self.calls = 0
        FakeProxy.opened.append(self)

    def __call__(self, *args, **kwargs):
        self.calls += 1
        outcome = FakeProxy.outcomes.pop(0)
        if isinstance(outcome, Exception):
            raise outcome
        return outcome

    def close(self):
        self.closed = True


@pytest.fixture
def proxies(monkeypatch):
    FakeProxy.opened = []
    monkeypatch.setattr(rospy, "ServiceProxy", FakeProxy)
    return FakeProxy


def test_a_dropped_connection_reopens_and_repeats(proxies):
    proxies.outcomes = [rospy.ServiceException("unable to receive data from sender"), "answer"]
    service = common.PersistentService("/kb/query", object, repeat=True)
    assert service() == "answer"
    assert len(proxies.opened) == 2 and proxies.opened[0].closed


def test_without_repeat_the_drop_is_raised_and_the_next_call_reconnects(proxies):
    proxies.outcomes = [rospy.ServiceException("unable to receive data from sender"), "later"]
    service = common.PersistentService("/planner/plan", object, repeat=False)
    with pytest.raises(rospy.ServiceException):
        service()
    assert service() == "later"
    assert len(proxies.opened) == 2


def test_a_handler_error_is_final(proxies):
    proxies.outcomes = [rospy.ServiceException("service [/kb/update] responded with an error: bad fact"), "x"]
    service = common.PersistentService("/kb/update", object, repeat=True)
    with pytest.raises(rospy.ServiceException, match="responded with an error"):
        service()
    assert proxies.opened[0].calls == 1       # not repeated
