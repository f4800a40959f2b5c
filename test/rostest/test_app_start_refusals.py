#!/usr/bin/env python3
"""rostest: start-up refusals (issue 12, items 8, 10, 13): an unknown planner name, a malformed
APP and a planning system that never comes up each end the controller with a clear reason in a
written report, and the node does not die with a traceback. A planner interface given an unknown
planner refuses to start."""
import json
import os
import sys
import time

import rosnode
import rospy
import rostest

from rostest_base import RostestCase, app_report


class AppStartRefusals(RostestCase):
    node_name = "test_app_start_refusals"

    def report(self, node):
        latched = app_report(node, timeout=120)
        path = os.path.join(os.environ["ROS_HOME"], "app_start", f"{node[4:]}.json")
        deadline = time.monotonic() + 10
        while not os.path.exists(path) and time.monotonic() < deadline:
            time.sleep(0.1)
        with open(path) as f:
            written = json.load(f)
        self.assertEqual(written, latched)
        self.assertFalse(written["completed"])
        self.assertEqual(written["transitions"], [])
        return written["stop_reason"]

    def test_an_unknown_planner_is_refused_with_the_known_ones(self):
        reason = self.report("app_warp")
        self.assertIn("unknown planner 'warp'", reason)
        for name in ("lama", "lama-first", "ff", "bfws", "dual-bfws"):
            self.assertIn(name, reason)

    def test_a_non_string_start_state_is_an_error_with_its_path(self):
        reason = self.report("app_bad_json")
        self.assertIn("invalid APP", reason)
        self.assertIn("$.Transitions[0].StartState: must be a state name (a string), not a list", reason)

    def test_services_that_do_not_come_up_are_named(self):
        reason = self.report("app_no_services")
        self.assertIn("did not come up within 3 s", reason)
        self.assertIn("/rosplan_knowledge_base/query_state", reason)

    def test_a_planner_interface_with_an_unknown_planner_does_not_start(self):
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            if "/planner_warp" not in rosnode.get_node_names():
                try:
                    rospy.wait_for_service("/planner_warp/planning_server_params", timeout=0.1)
                    self.fail("the planner interface with planner 'warp' offers its services")
                except rospy.ROSException:
                    return
            time.sleep(0.5)
        self.fail("the planner interface with planner 'warp' is still running")


if __name__ == "__main__":
    rostest.rosrun("farmbot_rosplan", "app_start_refusals", AppStartRefusals, sys.argv)
