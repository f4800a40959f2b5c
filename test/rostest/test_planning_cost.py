#!/usr/bin/env python3
"""Cost domain end to end: the generated problem keeps move-distance values and the metric,
and after the dispatch total-cost equals the sum of the plan's move distances."""
import rospy
import rostest
from std_msgs.msg import String
from std_srvs.srv import Empty

from test_planning_helpers import PlanningCase, functions


class CostDomain(PlanningCase):
    def test_total_cost_follows_the_moves(self):
        distance = functions("move-distance")
        self.assertGreater(len(distance), 0)
        self.assertEqual(functions("total-cost"), {(): 0.0})

        rospy.ServiceProxy("/rosplan_problem_interface/problem_generation_server", Empty)()
        problem = rospy.wait_for_message("/rosplan_problem_interface/problem_instance", String, timeout=60).data
        self.assertIn("(:metric minimize (total-cost))", problem)
        self.assertEqual(problem.count("(move-distance "), len(distance))

        rospy.ServiceProxy("/rosplan_planner_interface/planning_server", Empty)()
        moves = self.parse_and_dispatch()
        self.assertGreater(len(moves), 0)
        self.assertEqual(functions("total-cost"), {(): sum(distance[m] for m in moves)})


if __name__ == "__main__":
    rostest.rosrun("farmbot_rosplan", "planning_cost", CostDomain)
