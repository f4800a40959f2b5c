#!/usr/bin/env python3
"""A running dispatch stops when its actionlib goal is cancelled or ~cancel_dispatch is called;
the dispatcher then answers the next plan normally."""
import threading

import actionlib
import rospy
import rostest

from farmbot_rosplan import srv as fs
from farmbot_rosplan.msg import ActionFeedback, NonBlockingDispatchAction, NonBlockingDispatchGoal
from std_srvs.srv import Empty
from rostest_base import kb_attributes
from test_planning_helpers import PlanningCase, rosservice


class Cancel(PlanningCase):
    @classmethod
    def setUpClass(cls):
        super().setUpClass()
        cls.enabled = threading.Event()
        rospy.Subscriber("/rosplan_plan_dispatcher/action_feedback", ActionFeedback, cls._on_feedback)

    running = set()     # (plan_id, action_id) enabled and not yet finished
    lock = threading.Lock()

    @classmethod
    def _on_feedback(cls, msg):
        with cls.lock:
            if msg.status == ActionFeedback.ACTION_ENABLED:
                cls.running.add((msg.plan_id, msg.action_id))
                cls.enabled.set()
            elif msg.status in (ActionFeedback.ACTION_SUCCEEDED_TO_GOAL_STATE, ActionFeedback.ACTION_FAILED):
                cls.running.discard((msg.plan_id, msg.action_id))

    def plan(self):
        # a cancelled dispatch leaves its current action running: let it finish before the reset
        deadline = rospy.Time.now() + rospy.Duration(60)
        while self.running and rospy.Time.now() < deadline:
            rospy.sleep(0.1)
        self.assertFalse(self.running, "an action of the previous dispatch never finished")
        code, out = rosservice("/rosplan_knowledge_base/reset")
        self.assertTrue(out["success"], out)
        self.generate_plan_parse()
        rospy.sleep(1.0)   # the dispatcher stores the latched plan from its subscriber thread
        self.enabled.clear()

    def watered(self):
        return len(kb_attributes("propositions", "watered"))

    def test_1_cancel_the_actionlib_goal(self):
        self.plan()
        client = actionlib.SimpleActionClient("/rosplan_plan_dispatcher/dispatch_plan_action",
                                              NonBlockingDispatchAction)
        self.assertTrue(client.wait_for_server(rospy.Duration(60)))
        client.send_goal(NonBlockingDispatchGoal())
        self.assertTrue(self.enabled.wait(60), "no action started")
        client.cancel_goal()
        self.assertTrue(client.wait_for_result(rospy.Duration(60)))
        self.assertEqual(client.get_state(), actionlib.GoalStatus.PREEMPTED)
        result = client.get_result()
        self.assertFalse(result.success)
        self.assertIn("cancelled", result.message)
        self.assertLess(self.watered(), 4)

    def test_2_cancel_dispatch_service(self):
        self.plan()
        answer = {}

        def dispatch():
            answer["res"] = rospy.ServiceProxy("/rosplan_plan_dispatcher/dispatch_plan", fs.DispatchService)()
        worker = threading.Thread(target=dispatch)
        worker.start()
        self.assertTrue(self.enabled.wait(60), "no action started")
        rospy.ServiceProxy("/rosplan_plan_dispatcher/cancel_dispatch", Empty)()
        worker.join(60)
        self.assertFalse(worker.is_alive())
        self.assertFalse(answer["res"].success)
        self.assertIn("cancelled", answer["res"].message)
        self.assertLess(self.watered(), 4)

    def test_3_the_next_dispatch_runs_to_the_end(self):
        self.plan()
        res = rospy.ServiceProxy("/rosplan_plan_dispatcher/dispatch_plan", fs.DispatchService)()
        self.assertTrue(res.success and res.goal_achieved, res.message)
        self.assertEqual(self.watered(), 4)


if __name__ == "__main__":
    rostest.rosrun("farmbot_rosplan", "planning_cancel", Cancel)
