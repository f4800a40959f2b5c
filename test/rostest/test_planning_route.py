#!/usr/bin/env python3
"""The route optimiser after the planner: ~planner_status reports the move cost before and after,
the plan cost is the cost after, and the plan dispatches to the goal with exactly that move cost."""
import json
import math
import unittest

import rospy
import rostest
from std_msgs.msg import String
from std_srvs.srv import Empty

from farmbot_rosplan import srv as fs
from farmbot_rosplan.msg import CompletePlan, PlannerStatus
from test_planning_helpers import ALL_SERVICES, sim_ready, wait_for_services


class RouteOptimiser(unittest.TestCase):
    # run by rostest under its own master (planning_route.test); pytest's collection must skip it
    __test__ = False

    @classmethod
    def setUpClass(cls):
        rospy.init_node("planning_route_test", anonymous=True)
        wait_for_services(ALL_SERVICES)
        assert sim_ready(), "the simulated action interface did not subscribe"

    def functions(self, name):
        attrs = rospy.ServiceProxy("/rosplan_knowledge_base/state/functions", fs.GetAttributeService)(name).attributes
        return {tuple(kv.value for kv in a.values): a.function_value for a in attrs}

    def test_the_optimised_plan_reports_and_dispatches_its_cost(self):
        distance = self.functions("move-distance")
        distance.update({(p, p): 0.0 for p, _ in list(distance)})
        rospy.ServiceProxy("/rosplan_problem_interface/problem_generation_server", Empty)()
        rospy.ServiceProxy("/rosplan_planner_interface/planning_server", Empty)()
        status = rospy.wait_for_message("/rosplan_planner_interface/planner_status", PlannerStatus, timeout=60)
        self.assertTrue(status.plan_found and status.route_optimized, status.message)
        self.assertFalse(math.isnan(status.move_cost_before))
        self.assertLessEqual(status.move_cost_after, status.move_cost_before)
        self.assertEqual(status.route_changed, status.move_cost_after < status.move_cost_before)
        self.assertEqual(status.plan_cost, status.move_cost_after)   # total-cost starts at 0 here
        self.assertGreater(status.route_time, 0.0)
        self.assertIn("route ", status.message)
        # the planner's own route, for the live view: the positions of the plan before the optimiser
        before = json.loads(rospy.wait_for_message("/rosplan_planner_interface/route_before", String,
                                                   timeout=30).data)
        if status.route_changed:
            self.assertIsInstance(before, list)
            self.assertEqual(sum(distance[(a, b)] for a, b in zip(before, before[1:])), status.move_cost_before)
        else:
            self.assertIsNone(before)

        rospy.ServiceProxy("/rosplan_parsing_interface/parse_plan", Empty)()
        plan = rospy.wait_for_message("/rosplan_parsing_interface/complete_plan", CompletePlan, timeout=60).plan
        rospy.sleep(1.0)   # the dispatcher stores the latched plan from its subscriber thread
        res = rospy.ServiceProxy("/rosplan_plan_dispatcher/dispatch_plan", fs.DispatchService)()
        self.assertTrue(res.success and res.goal_achieved, res.message)
        moves = [tuple(kv.value for kv in a.parameters) for a in plan if a.name == "move"]
        self.assertEqual(sum(distance[m] for m in moves), status.move_cost_after)
        self.assertEqual(self.functions("total-cost"), {(): status.move_cost_after})


if __name__ == "__main__":
    rostest.rosrun("farmbot_rosplan", "planning_route", RouteOptimiser)
