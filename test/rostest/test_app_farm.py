#!/usr/bin/env python3
"""rostest: the garden runs itself for 21 transitions (farm.launch, simulated FarmBot).

Checks the thesis's observations of the run: d0 once, then d1/d2 and d3/d4
alternating by the history rule; every transition succeeded, which the
controller only reports after its achievement goals held in the KB;
moisture makes both water_plant and skip_watering_plant appear; weeds are
detected and removed; and the KB's final state agrees.
"""
import sys

import rospy
import rostest
from diagnostic_msgs.msg import KeyValue

from farmbot_rosplan.msg import KnowledgeItem
from farmbot_rosplan.srv import KnowledgeQueryService
from rostest_base import RostestCase, kb_attributes


class AppFarmTest(RostestCase):
    node_name = "test_app_farm"
    report_timeout = 840

    def test_run_completes_21_transitions(self):
        self.assertTrue(self.report["completed"], self.report.get("stop_reason"))
        self.assertEqual(len(self.report["transitions"]), 21)
        self.assertTrue(all(t["succeeded"] for t in self.report["transitions"]))

    def test_history_rule_sequence(self):
        seq = self.report["sequence"]
        self.assertEqual(seq[0], "d0")
        self.assertEqual(seq.count("d0"), 1)
        self.assertEqual(seq[1:], ["d1", "d2", "d3", "d4"] * 5)

    def test_both_watering_outcomes_and_weeding_appear(self):
        totals = {}
        for t in self.report["transitions"]:
            for name, n in t["actions"].items():
                totals[name] = totals.get(name, 0) + n
        self.assertGreater(totals.get("water_plant", 0), 0, totals)
        self.assertGreater(totals.get("skip_watering_plant", 0), 0, totals)
        self.assertEqual(totals.get("check_need_water", 0), 5 * 15, totals)
        self.assertEqual(totals.get("detect_weed", 0), 5 * 15, totals)
        self.assertGreater(totals.get("remove_weed", 0), 0, totals)
        self.assertEqual(totals.get("place_seed", 0), 15, totals)

    def test_every_weed_found_is_removed(self):
        # at the thesis's spawn rate (0.1 per plant every 20 s) hundreds of weeds are found; they stay
        # at plant level in the problem, and the action interface pulls each one
        b = self.report["breakdown"]
        self.assertGreater(b["weeds_found"], 0, b)
        self.assertEqual(b["weeds_removed"], b["weeds_found"], b)

    def test_final_kb_state(self):
        query = rospy.ServiceProxy("/rosplan_knowledge_base/query_state", KnowledgeQueryService)
        items = [KnowledgeItem(knowledge_type=KnowledgeItem.FACT, attribute_name="plant-at",
                               values=[KeyValue("x", f"position{i}"), KeyValue("p", f"plant{i}")])
                 for i in range(1, 16)]
        self.assertTrue(query(knowledge=items).all_true)
        self.assertEqual(kb_attributes("propositions", "weed-at"), [], "weeds left in the KB after the last d4")


if __name__ == "__main__":
    rostest.rosrun("farmbot_rosplan", "app_farm", AppFarmTest, sys.argv)
