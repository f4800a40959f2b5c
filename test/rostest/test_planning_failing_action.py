#!/usr/bin/env python3
"""A failing action stops the dispatch with success false; the KB then holds exactly the
effects of the actions before it (checked against the core KB replaying that prefix)."""
import threading

import rospy
import rostest

from farmbot_rosplan.dispatch.actions import ground
from farmbot_rosplan.kb import KnowledgeBase
from farmbot_rosplan.msg import ActionDispatch, ActionFeedback
from farmbot_rosplan.pddl.reader import load_domain, load_problem
from farmbot_rosplan.ros import convert
from rostest_base import kb_attributes
from test_planning_helpers import PlanningCase, complete_plan, rosservice


class FailingAction(PlanningCase):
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

        self.generate_plan_parse()
        plan = complete_plan()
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
        got = sorted((m.attribute_name, tuple(kv.value for kv in m.values), m.is_negative)
                     for m in kb_attributes("propositions"))
        want = sorted((i.name, i.args, i.negated) for i in expected.propositions())
        self.assertEqual(got, want)
        self.assertNotIn(("watered", ("posb", "b"), False), got)


if __name__ == "__main__":
    rostest.rosrun("farmbot_rosplan", "planning_failing_action", FailingAction)
