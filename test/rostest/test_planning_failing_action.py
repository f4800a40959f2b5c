#!/usr/bin/env python3
"""A failing action stops the dispatch with success false; the KB then holds exactly the
effects of the actions before it (checked against the core KB replaying that prefix)."""
import threading
import unittest

import rospy
import rostest

from farmbot_rosplan import srv as fs
from farmbot_rosplan.dispatch.actions import ground
from farmbot_rosplan.kb import KnowledgeBase
from farmbot_rosplan.msg import ActionDispatch, ActionFeedback, CompletePlan
from farmbot_rosplan.pddl.reader import load_domain, load_problem
from farmbot_rosplan.ros import convert
from test_planning_helpers import ALL_SERVICES, rosservice, sim_ready, wait_for_services


class FailingAction(unittest.TestCase):
    # run by rostest under its own master (planning_*.test); pytest's collection must skip it
    __test__ = False

    @classmethod
    def setUpClass(cls):
        rospy.init_node("planning_test", anonymous=True)
        wait_for_services(ALL_SERVICES)
        assert sim_ready(), "the simulated action interface did not subscribe"

    def test_failure_stops_the_dispatch_and_keeps_earlier_effects_only(self):
        dispatched, feedback, lock = [], [], threading.Lock()

        def on_dispatch(msg):
            with lock:
                dispatched.append(msg.action_id)

        def on_feedback(msg):
            with lock:
                feedback.append((msg.action_id, msg.status, {kv.key: kv.value for kv in msg.information}))
        rospy.Subscriber("/rosplan_plan_dispatcher/action_dispatch", ActionDispatch, on_dispatch)
        rospy.Subscriber("/rosplan_plan_dispatcher/action_feedback", ActionFeedback, on_feedback)

        for service in ("/rosplan_problem_interface/problem_generation_server",
                        "/rosplan_planner_interface/planning_server", "/rosplan_parsing_interface/parse_plan"):
            code, out = rosservice(service)
            self.assertEqual(code, 0, f"{service}: {out}")
        plan = rospy.wait_for_message("/rosplan_parsing_interface/complete_plan", CompletePlan, timeout=60).plan
        actions = [convert.dispatch_from_msg(m) for m in plan]
        failing = [a.action_id for a in actions if a.name == "water_plant" and a.args == ("posb", "b")]
        self.assertEqual(len(failing), 1, "the plan must water plant b once")
        failed_id = failing[0]

        code, out = rosservice("/rosplan_plan_dispatcher/dispatch_plan")
        self.assertEqual(code, 0, out)
        self.assertFalse(out["success"])
        self.assertFalse(out["goal_achieved"])
        self.assertIn("simulated failure of (water_plant posb b)", out["message"])

        # the dispatch stopped at the failed action
        deadline = rospy.Time.now() + rospy.Duration(30)
        while rospy.Time.now() < deadline and not any(f[0] == failed_id and f[1] == ActionFeedback.ACTION_FAILED
                                                      for f in feedback):
            rospy.sleep(0.1)
        with lock:
            self.assertEqual(max(dispatched), failed_id)
            failures = [f for f in feedback if f[1] == ActionFeedback.ACTION_FAILED]
        self.assertEqual(len(failures), 1)
        self.assertIn("simulated failure", failures[0][2]["reason"])

        # the KB holds the effects of the actions before it, nothing more
        domain = load_domain(rospy.get_param("/rosplan_knowledge_base/domain_path"))
        expected = KnowledgeBase(domain)
        expected.load_problem(load_problem(rospy.get_param("/rosplan_knowledge_base/problem_path"), domain))
        for action in actions[:failed_id]:
            expected.apply_effects(ground(action, domain.operator(action.name)))
        props = rospy.ServiceProxy("/rosplan_knowledge_base/state/propositions", fs.GetAttributeService)("").attributes
        got = sorted((m.attribute_name, tuple(kv.value for kv in m.values), m.is_negative) for m in props)
        want = sorted((i.name, i.args, i.negated) for i in expected.propositions())
        self.assertEqual(got, want)
        self.assertNotIn(("watered", ("posb", "b"), False), got)


if __name__ == "__main__":
    rostest.rosrun("farmbot_rosplan", "planning_failing_action", FailingAction)
