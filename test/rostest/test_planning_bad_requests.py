#!/usr/bin/env python3
"""Bad requests are refused with a reason, keep every node up and change nothing."""
import unittest

import rosnode
import rospy
import rostest

from farmbot_rosplan.msg import PlannerStatus
from test_planning_helpers import ALL_SERVICES, fact_yaml, rosservice, state, update_array_yaml, wait_for_services

ADD, ADD_GOAL = 0, 1
NODES = ["/rosplan_knowledge_base", "/rosplan_problem_interface", "/rosplan_planner_interface",
         "/rosplan_parsing_interface", "/rosplan_plan_dispatcher"]
SLEEPER = "python3 -c 'import time; time.sleep(600)' DOMAIN PROBLEM"


class BadRequests(unittest.TestCase):
    # run by rostest under its own master (planning_*.test); pytest's collection must skip it
    __test__ = False

    @classmethod
    def setUpClass(cls):
        rospy.init_node("planning_test", anonymous=True)
        wait_for_services(ALL_SERVICES)
        cls.initial = state()

    def tearDown(self):
        for node in NODES:
            self.assertTrue(rosnode.rosnode_ping(node, max_count=1), f"{node} is down")

    def assert_refused(self, update_yaml, reason):
        code, out = rosservice("/rosplan_knowledge_base/update", update_yaml)
        self.assertEqual(code, 0, out)
        self.assertFalse(out["success"])
        self.assertIn(reason, out["message"])
        self.assertEqual(state(), self.initial)

    def test_unknown_predicate(self):
        self.assert_refused(f"{{update_type: {ADD}, knowledge: {fact_yaml('farmbot-att', ('x', 'home'))}}}",
                            "unknown predicate 'farmbot-att'")

    def test_wrong_arity(self):
        self.assert_refused(f"{{update_type: {ADD}, knowledge: {fact_yaml('farmbot-at', ('x', 'home'), ('y', 'posa'))}}}",
                            "farmbot-at takes 1 argument(s)")

    def test_unknown_object(self):
        self.assert_refused(f"{{update_type: {ADD_GOAL}, knowledge: {fact_yaml('watered', ('x', 'pose'), ('p', 'e'))}}}",
                            "unknown object 'pose'")

    def test_update_array_with_one_bad_item_changes_nothing(self):
        items = [fact_yaml("farmbot-at", ("x", "posa")), fact_yaml("farmbot-at", ("x", "mars"))]
        code, out = rosservice("/rosplan_knowledge_base/update_array", update_array_yaml([ADD, ADD], items))
        self.assertFalse(out["success"])
        self.assertIn("update 1", out["message"])
        self.assertEqual(state(), self.initial)

    def test_operator_details_of_an_unknown_operator(self):
        code, out = rosservice("/rosplan_knowledge_base/domain/operator_details", "name: 'fly'")
        self.assertNotEqual(code, 0)
        self.assertIn("unknown operator 'fly'", out)
        code, out = rosservice("/rosplan_knowledge_base/domain/operator_details", "name: 'water_plant'")
        self.assertEqual(code, 0, out)
        self.assertEqual([p["key"] for p in out["op"]["formula"]["typed_parameters"]], ["x", "p"])

    def test_dispatch_with_no_plan(self):
        code, out = rosservice("/rosplan_plan_dispatcher/dispatch_plan")
        self.assertEqual(code, 0, out)
        self.assertFalse(out["success"])
        self.assertIn("no plan", out["message"])
        code, out = rosservice("/rosplan_parsing_interface/parse_plan")
        self.assertNotEqual(code, 0)
        self.assertIn("no planner output", out)
        self.assertEqual(state(), self.initial)

    def plan_with(self, command, use_problem_topic=False):
        problem = rospy.get_param("/rosplan_planner_interface/problem_path")
        code, out = rosservice("/rosplan_planner_interface/planning_server_params",
            f"{{domain_path: '', problem_path: '{problem}', data_path: '', planner_command: \"{command}\", "
            f"use_problem_topic: {str(use_problem_topic).lower()}}}")
        self.assertEqual(code, 0, out)
        status = rospy.wait_for_message("/rosplan_planner_interface/planner_status", PlannerStatus, timeout=60)
        return out, status

    def generate(self):
        code, out = rosservice("/rosplan_problem_interface/problem_generation_server")
        self.assertEqual(code, 0, out)

    def test_a_planner_that_times_out(self):
        self.generate()
        out, status = self.plan_with(SLEEPER)
        self.assertFalse(out["plan_found"])
        self.assertIn("timeout", out["message"])
        self.assertEqual(status.status, "timeout")
        self.assertEqual(state(), self.initial)

    def test_a_planner_command_that_does_not_exist(self):
        self.generate()
        out, status = self.plan_with("no_such_planner_binary DOMAIN PROBLEM")
        self.assertFalse(out["plan_found"])
        self.assertIn("not-installed", out["message"])
        self.assertIn("no_such_planner_binary", out["message"])
        self.assertEqual((status.status, status.has_exit_code), ("not-installed", False))

    def test_a_crashing_planner_keeps_its_exit_status(self):
        self.generate()
        out, status = self.plan_with("python3 -c 'import sys; sys.exit(3)' DOMAIN PROBLEM")
        self.assertFalse(out["plan_found"])
        self.assertEqual((status.status, status.has_exit_code, status.exit_code), ("error", True, 3))
        self.assertIn("exited 3", out["message"])

    def test_a_problem_with_no_solution(self):
        # plant b stands at posb: watering it at posa is impossible
        impossible = fact_yaml("watered", ("x", "posa"), ("p", "b"))
        code, out = rosservice("/rosplan_knowledge_base/update", f"{{update_type: {ADD_GOAL}, knowledge: {impossible}}}")
        self.assertTrue(out["success"], out)
        try:
            self.generate()
            code, out = rosservice("/rosplan_planner_interface/planning_server")
            self.assertNotEqual(code, 0)
            self.assertIn("unsolvable", out)
            status = rospy.wait_for_message("/rosplan_planner_interface/planner_status", PlannerStatus, timeout=60)
            self.assertEqual(status.status, "unsolvable")
            self.assertFalse(status.plan_found)
        finally:
            code, out = rosservice("/rosplan_knowledge_base/update", f"{{update_type: 3, knowledge: {impossible}}}")
            self.assertTrue(out["success"], out)
        self.assertEqual(state(), self.initial)


if __name__ == "__main__":
    rostest.rosrun("farmbot_rosplan", "planning_bad_requests", BadRequests)
