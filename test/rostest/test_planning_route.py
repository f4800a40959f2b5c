#!/usr/bin/env python3
"""The route optimiser after the planner: ~planner_status reports the move cost before and after,
the plan cost is the cost after, and the plan dispatches to the goal with exactly that move cost."""
import json
import math

import rospy
import rostest
from std_msgs.msg import String
from std_srvs.srv import Empty

from farmbot_rosplan.msg import PlannerStatus
from test_planning_helpers import PlanningCase, functions


class RouteOptimiser(PlanningCase):
    node_name = "planning_route_test"

    def test_the_optimised_plan_reports_and_dispatches_its_cost(self):
        distance = functions("move-distance")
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

        moves = self.parse_and_dispatch()
        self.assertEqual(sum(distance[m] for m in moves), status.move_cost_after)
        self.assertEqual(functions("total-cost"), {(): status.move_cost_after})


if __name__ == "__main__":
    rostest.rosrun("farmbot_rosplan", "planning_route", RouteOptimiser)
