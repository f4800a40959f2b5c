#!/usr/bin/env python3
"""rostest: a user's APP (test/rostest/data/app_three_way_tie.json) through farm.launch app:=FILE.

Out of 'ready' three transitions tie (west, east, north, written in that order, which is not
alphabetical): the history rule takes the one taken least often, ties by the order written, so
each is taken once in turn. 'rest' asks for what already holds (the gantry at home): it
succeeds without a planner call.
"""
import sys

import rostest

from rostest_base import RostestCase, kb_attributes


class UserProgramTest(RostestCase):
    node_name = "test_app_user_program"
    report_timeout = 540

    def test_ties_taken_in_the_order_written(self):
        self.assertTrue(self.report["completed"], self.report.get("stop_reason"))
        self.assertEqual(self.report["sequence"],
                         ["west", "go-home", "rest", "east", "go-home", "rest", "north", "go-home", "rest"])
        self.assertEqual(self.report["history"], {"west": 1, "east": 1, "north": 1, "go-home": 3, "rest": 3})

    def test_goal_that_holds_needs_no_planner(self):
        for t in self.report["transitions"]:
            if t["name"] == "rest":
                self.assertEqual((t["planner"], t["planning_time"], t["plan_length"]), ("none", 0.0, 0), t)
            else:
                self.assertEqual(t["planner"], "ff", t)
                self.assertGreater(t["plan_length"], 0, t)

    def test_kb_ends_at_home(self):
        facts = kb_attributes("propositions", "farmbot-at")
        self.assertEqual([[kv.value for kv in f.values] for f in facts], [["home"]])


if __name__ == "__main__":
    rostest.rosrun("farmbot_rosplan", "app_user_program", UserProgramTest, sys.argv)
