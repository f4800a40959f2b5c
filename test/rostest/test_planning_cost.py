#!/usr/bin/env python3
"""Cost domain end to end: the generated problem keeps move-distance values and the metric,
and after the dispatch total-cost equals the sum of the plan's move distances."""
import unittest

import rospy
import rostest
from std_msgs.msg import String
from std_srvs.srv import Empty

from farmbot_rosplan import srv as fs
from farmbot_rosplan.msg import CompletePlan
from test_planning_helpers import ALL_SERVICES, sim_ready, wait_for_services


class CostDomain(unittest.TestCase):
    # run by rostest under its own master (planning_*.test); pytest's collection must skip it
    __test__ = False

    @classmethod
    def setUpClass(cls):
        rospy.init_node("planning_test", anonymous=True)
        wait_for_services(ALL_SERVICES)
        assert sim_ready(), "the simulated action interface did not subscribe"

    def functions(self, name):
        attrs = rospy.ServiceProxy("/rosplan_knowledge_base/state/functions", fs.GetAttributeService)(name).attributes
        return {tuple(kv.value for kv in a.values): a.function_value for a in attrs}

    def test_total_cost_follows_the_moves(self):
        distance = self.functions("move-distance")
        self.assertGreater(len(distance), 0)
        self.assertEqual(self.functions("total-cost"), {(): 0.0})

        rospy.ServiceProxy("/rosplan_problem_interface/problem_generation_server", Empty)()
        problem = rospy.wait_for_message("/rosplan_problem_interface/problem_instance", String, timeout=60).data
        self.assertIn("(:metric minimize (total-cost))", problem)
        self.assertEqual(problem.count("(move-distance "), len(distance))

        rospy.ServiceProxy("/rosplan_planner_interface/planning_server", Empty)()
        rospy.ServiceProxy("/rosplan_parsing_interface/parse_plan", Empty)()
        plan = rospy.wait_for_message("/rosplan_parsing_interface/complete_plan", CompletePlan, timeout=60).plan
        rospy.sleep(1.0)   # the dispatcher stores the latched plan from its subscriber thread
        res = rospy.ServiceProxy("/rosplan_plan_dispatcher/dispatch_plan", fs.DispatchService)()
        self.assertTrue(res.success and res.goal_achieved, res.message)

        moves = [tuple(kv.value for kv in a.parameters) for a in plan if a.name == "move"]
        self.assertGreater(len(moves), 0)
        self.assertEqual(self.functions("total-cost"), {(): sum(distance[m] for m in moves)})


if __name__ == "__main__":
    rostest.rosrun("farmbot_rosplan", "planning_cost", CostDomain)
