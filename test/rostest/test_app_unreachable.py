#!/usr/bin/env python3
"""rostest: an unreachable next goal stops the APP cleanly, with the reason, without hanging."""
import json
import sys
import unittest

import rospy
import rostest
from std_msgs.msg import String

from farmbot_rosplan.srv import GetAttributeService


class AppUnreachableTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rospy.init_node("test_app_unreachable")
        cls.report = json.loads(rospy.wait_for_message("/app_controller/report", String, timeout=240).data)

    def test_stops_after_the_reachable_transition_with_both_planners_reasons(self):
        r = self.report
        self.assertFalse(r["completed"])
        self.assertEqual(r["sequence"], ["reachable"])
        self.assertEqual(r["final_state"], "p1")
        self.assertIn("unreachable", r["stop_reason"])
        self.assertIn("no plan found", r["stop_reason"])
        self.assertIn("ff:", r["stop_reason"])
        self.assertIn("lama-first:", r["stop_reason"])
        failed = r["transitions"][-1]
        self.assertFalse(failed["succeeded"])
        self.assertEqual(failed["plan_length"], 0)

    def test_kb_is_left_consistent(self):
        props = rospy.ServiceProxy("/rosplan_knowledge_base/state/propositions", GetAttributeService)
        at = [tuple(kv.value for kv in a.values) for a in props(predicate_name="farmbot-at").attributes]
        self.assertEqual(at, [("posseedtray",)])


if __name__ == "__main__":
    rostest.rosrun("farmbot_rosplan", "app_unreachable", AppUnreachableTest, sys.argv)
