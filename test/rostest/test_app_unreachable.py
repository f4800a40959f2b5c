#!/usr/bin/env python3
"""rostest: an unreachable next goal stops the APP cleanly, with the reason, without hanging."""
import sys

import rostest

from rostest_base import RostestCase, kb_attributes


class AppUnreachableTest(RostestCase):
    node_name = "test_app_unreachable"
    report_timeout = 240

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
        at = [tuple(kv.value for kv in a.values) for a in kb_attributes("propositions", "farmbot-at")]
        self.assertEqual(at, [("posseedtray",)])


if __name__ == "__main__":
    rostest.rosrun("farmbot_rosplan", "app_unreachable", AppUnreachableTest, sys.argv)
