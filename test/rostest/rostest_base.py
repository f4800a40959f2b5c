"""The start every rostest node shares (RostestCase), and the waits and KB reads they repeat.

Not a test itself. rostest runs each test_*.py of this directory as a script, so the directory
is sys.path[0] and ``import rostest_base`` finds this file. Importing it also puts test/ on
sys.path, for test/testdata.py: the plans the unit tier uses too.
"""
import json
import sys
import time
import unittest
from pathlib import Path

import rospy
from std_msgs.msg import String

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))   # test/, for testdata
from testdata import PLANS, plan_text  # noqa: E402,F401  (for the nodes: import them from here)

TIMEOUT = 120.0   # generous: the machine is shared and slow
ACTION_DISPATCH = "/rosplan_plan_dispatcher/action_dispatch"


def wait_for_services(names, timeout=TIMEOUT):
    """Every service in ``names`` is up, within ``timeout`` seconds in all."""
    deadline = time.monotonic() + timeout
    for name in names:
        rospy.wait_for_service(name, timeout=max(1.0, deadline - time.monotonic()))


def wait_for_subscriber(topic, node_part, timeout=TIMEOUT):
    """True once a node whose name contains ``node_part`` subscribes to ``topic``: the action
    interfaces subscribe to action_dispatch only once they have the KB."""
    import rosgraph
    master = rosgraph.Master(rospy.get_name())
    topic = rospy.resolve_name(topic)   # a relative name (names.py) as the master has it
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        _, subs, _ = master.getSystemState()
        if any(t == topic and any(node_part in n for n in nodes) for t, nodes in subs):
            return True
        time.sleep(0.2)
    return False


def wait_for_param(name, timeout=TIMEOUT):
    """The parameter's value once a node has set it (to anything but 0 or empty), else None."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = rospy.get_param(name, None)
        if value:
            return value
        time.sleep(0.1)
    return None


def app_report(node="app_controller", timeout=TIMEOUT):
    """The APP controller's latched JSON report, as a dict."""
    return json.loads(rospy.wait_for_message(f"/{node}/report", String, timeout=timeout).data)


def kb_attributes(what, name=""):
    """The KB's ``state/<what>`` (propositions, functions or goals) named ``name`` (all when empty),
    through a rospy proxy: faster than the rosservice CLI."""
    from farmbot_rosplan.srv import GetAttributeService
    proxy = rospy.ServiceProxy(f"/rosplan_knowledge_base/state/{what}", GetAttributeService)
    return list(proxy(predicate_name=name).attributes)


class RostestCase(unittest.TestCase):
    """A rostest node: ``setUpClass`` starts the node and waits for what the class names.

    services          services to be up (within ``timeout`` in all)
    action_interface  a part of the name of the action interface that must subscribe to
                      action_dispatch before the tests start (None: no wait)
    report_timeout    wait this long for the APP controller's report, into ``cls.report``
                      (None: no wait)
    """
    # run by rostest under its own master (test/rostest/*.test); pytest's collection must skip it
    __test__ = False
    node_name = "rostest_node"   # rostest renames the node to the .test file's test-name
    services = ()
    action_interface = None
    report_timeout = None
    timeout = TIMEOUT

    @classmethod
    def setUpClass(cls):
        rospy.init_node(cls.node_name, anonymous=True)
        wait_for_services(cls.services, cls.timeout)
        if cls.action_interface:
            assert wait_for_subscriber(ACTION_DISPATCH, cls.action_interface, cls.timeout), \
                f"the action interface ({cls.action_interface}) never subscribed to {ACTION_DISPATCH}"
        if cls.report_timeout is not None:
            cls.report = app_report(timeout=cls.report_timeout)
