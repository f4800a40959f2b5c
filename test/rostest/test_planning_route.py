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

    def test_a_plan_request_runs_under_its_own_limit_and_answers_the_whole_outcome(self):
        """~plan (the planning contract): the request's limit, not the node's ~planner_time_limit (60 s
        here), is the one the planner runs under, and the reply is what ~planner_status says, and more."""
        from farmbot_rosplan.ros import convert
        from farmbot_rosplan.srv import PlanningOutcomeService, PlanningOutcomeServiceRequest
        rospy.ServiceProxy("/rosplan_problem_interface/problem_generation_server", Empty)()
        resp = rospy.ServiceProxy("/rosplan_planner_interface/plan", PlanningOutcomeService)(
            PlanningOutcomeServiceRequest(planner="lama-first+route", time_limit=7.0))
        outcome = convert.outcome_from_response(resp)
        self.assertTrue(outcome.plan_found, outcome.message)
        self.assertEqual((outcome.time_limit, outcome.planner), (7.0, "lama-first"))
        self.assertIsNotNone(outcome.route)
        self.assertGreater(len(outcome.actions), 0)
        self.assertEqual([a.name for a in outcome.actions], [a.name for a in outcome.plan])
        status = rospy.wait_for_message("/rosplan_planner_interface/planner_status", PlannerStatus, timeout=30)
        self.assertEqual(convert.outcome_from_status(status).route, outcome.route)
        self.assertEqual((status.plan_cost, status.wall_time), (resp.status.plan_cost, resp.status.wall_time))
        refused = rospy.ServiceProxy("/rosplan_planner_interface/plan", PlanningOutcomeService)(
            PlanningOutcomeServiceRequest(planner="warp", time_limit=7.0))
        self.assertEqual((refused.status.plan_found, refused.status.status), (False, "error"))
        self.assertIn("'warp' is not a planner of this node", refused.status.message)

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
