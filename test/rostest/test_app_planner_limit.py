#!/usr/bin/env python3
"""rostest: the APP controller's planner limit (5 s) wins over the planner interface's own (60 s):
each transition's planner_limit is 5 and its planning far below the node's minute (LAMA uses the whole
limit it is given). No timing is asserted beyond telling 5 s from 60 s."""
import sys

import rospy
import rostest

from rostest_base import RostestCase


class AppPlannerLimit(RostestCase):
    node_name = "test_app_planner_limit"
    report_timeout = 360

    def test_the_planner_ran_under_the_controllers_limit(self):
        self.assertEqual(rospy.get_param("/rosplan_planner_interface/planner_time_limit"), 60.0)
        self.assertEqual(self.report["config"]["planner_time_limit"], 5.0)
        self.assertTrue(self.report["completed"], self.report.get("stop_reason"))
        records = self.report["transitions"]
        self.assertEqual(len(records), 2)
        for t in records:
            self.assertEqual((t["planner"], t["planner_limit"]), ("lama", 5.0), t)
            self.assertLess(t["planning_time"], 40.0, t)


if __name__ == "__main__":
    rostest.rosrun("farmbot_rosplan", "app_planner_limit", AppPlannerLimit, sys.argv)
