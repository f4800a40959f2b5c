#!/usr/bin/env python3
"""rostest: two FarmBots at once on one ROS master and one broker (two_farms.test).

farm.launch runs twice, ns:=bed_a (device_1, the small garden) and ns:=bed_b (device_2, a
garden of its own, joining bed_a's broker), three transitions each, at the same time. Each
run completes; each KB ends agreeing with its own device as the device reports it over MQTT;
the two reports are separate files; each store names its own garden and device (and refuses
the other's); and nothing of either run lives on the un-namespaced ROSPlan names.
"""
import json
import sqlite3
import sys
import time
from pathlib import Path

import rosgraph
import rospy
import rostest
from std_msgs.msg import String

from rostest_base import RostestCase, app_report, wait_for_param

from farmbot_rosplan import paths
from farmbot_rosplan.farmbot.client import BrokerConfig, FarmbotClient
from farmbot_rosplan.farmbot.constants import CLIENT_ROLE
from farmbot_rosplan.ros.mqtt_broker import broker_login
from farmbot_rosplan.farmbot.device_sync import read_device, sync_updates
from farmbot_rosplan.garden import load_garden
from farmbot_rosplan.ros.knowledge_client import KnowledgeServiceClient
from farmbot_rosplan.store import FarmStore, StoreError, StoreIdentity
from farmbot_rosplan.sim.device import snapshot_of

TRANSITIONS = 3
#: namespace -> (device, garden)
BEDS = {"bed_a": ("device_1", "small"),
        "bed_b": ("device_2", str(paths.PACKAGE_ROOT / "test/rostest/data/garden_bed_b.json"))}
#: what either run would use in the root namespace (names.py resolved there)
ROOT_TOPICS = ("/rosplan_knowledge_base/status/update", "/rosplan_problem_interface/problem_instance",
               "/rosplan_planner_interface/planner_output", "/rosplan_planner_interface/planner_status",
               "/rosplan_parsing_interface/complete_plan", "/rosplan_plan_dispatcher/action_dispatch",
               "/rosplan_plan_dispatcher/action_feedback", "/app_controller/state")
ROOT_PREFIXES = ("/rosplan_", "/app_controller", "/farmbot_", "/farm_view", "/farm/")


class TwoFarmsTest(RostestCase):
    node_name = "test_two_farms"
    timeout = 200.0

    @classmethod
    def setUpClass(cls):
        super().setUpClass()
        cls.progress = {ns: [] for ns in BEDS}
        for ns in BEDS:     # one line per finished transition, with when it arrived
            rospy.Subscriber(f"/{ns}/app_controller/progress", String,
                             lambda msg, ns=ns: cls.progress[ns].append((time.monotonic(), msg.data)))
        cls.stray = []
        for topic in ROOT_TOPICS:
            rospy.Subscriber(topic, rospy.AnyMsg, lambda msg, topic=topic: cls.stray.append(topic))
        cls.work = Path(rospy.get_param("~work"))
        cls.reports = {ns: app_report(f"{ns}/app_controller", timeout=cls.timeout) for ns in BEDS}
        time.sleep(0.5)     # the last progress line may arrive just after the latched report

    def test_both_runs_complete(self):
        for ns, report in self.reports.items():
            self.assertTrue(report["completed"], f"{ns}: {report.get('stop_reason')}")
            self.assertEqual(report["sequence"], ["d0", "d1", "d2"], ns)
            self.assertTrue(all(t["succeeded"] for t in report["transitions"]), ns)

    def test_the_two_ran_at_the_same_time(self):
        spans = {}
        for ns, lines in self.progress.items():
            self.assertEqual(len(lines), TRANSITIONS, f"{ns}: progress lines {lines}")
            first = lines[0][0] - self.reports[ns]["transitions"][0]["total_wall"]
            spans[ns] = (first, lines[-1][0])
        (a0, a1), (b0, b1) = spans["bed_a"], spans["bed_b"]
        self.assertTrue(a0 < b1 and b0 < a1, f"the runs did not overlap: {spans}")

    def test_each_kb_agrees_with_its_own_device(self):
        port = int(rospy.get_param("/mqtt_broker/port"))
        positions = {}
        for ns, (device, garden_name) in BEDS.items():
            garden = load_garden(garden_name)
            facts = KnowledgeServiceClient(f"/{ns}/rosplan_knowledge_base").propositions()
            planted = {f.values[0][1] for f in facts if f.name == "plant-at"}
            self.assertEqual(planted, {p.name for p in garden.positions}, ns)
            username, password = broker_login(CLIENT_ROLE)     # the farm's broker admits only its parties
            client = FarmbotClient(BrokerConfig(host="127.0.0.1", port=port, device=device, username=username,
                                                password=password)).connect(timeout=30)
            try:
                view = read_device(client, timeout=30)
            finally:
                client.close()
            agree = sync_updates(view, garden, facts)
            self.assertEqual((agree.updates, agree.notes), ((), ()),
                             f"{ns}: the KB does not agree with {device} at {view.position}, tool {view.tool_name}")
            at = [f.values[0][1] for f in facts if f.name == "farmbot-at"]
            self.assertEqual(len(at), 1, f"{ns}: farmbot-at {at}")
            positions[ns] = view.position
        self.assertNotEqual(positions["bed_a"], positions["bed_b"], "both devices stand at one point")

    def test_the_reports_are_separate_files(self):
        for ns, report in self.reports.items():
            on_disk = json.loads((self.work / ns / "report.json").read_text())
            self.assertEqual(on_disk, report, ns)
            self.assertEqual([t["index"] for t in on_disk["transitions"]], list(range(TRANSITIONS)), ns)
            self.assertEqual(Path(on_disk["config"]["app_path"]).parent, self.work / ns)
        self.assertNotEqual(self.reports["bed_a"]["breakdown"], self.reports["bed_b"]["breakdown"])

    def test_each_store_names_its_own_garden_and_device(self):
        for ns, (device, garden_name) in BEDS.items():
            db = self.work / ns / "farm.db"
            con = sqlite3.connect(f"file:{db}?mode=ro", uri=True, timeout=10)
            try:
                garden, stored_device = con.execute("SELECT garden, device FROM header").fetchone()
                done = con.execute("SELECT COUNT(*) FROM transitions").fetchone()[0]
                sim = snapshot_of({p: json.loads(v) for p, v in con.execute(    # the device and its garden's parts
                    "SELECT part, value FROM state WHERE part = 'sim' OR part LIKE 'sim/garden/%'")})
            finally:
                con.close()
            self.assertEqual(garden.split("@")[0], load_garden(garden_name).name, ns)
            self.assertEqual(stored_device, device, ns)
            self.assertEqual(done, TRANSITIONS, ns)
            self.assertEqual(len(sim["garden"]["plants"]), len(load_garden(garden_name).positions), ns)
        # bed_a's store is not bed_b's, even where the garden would not tell them apart
        with self.assertRaises(StoreError) as refused:
            FarmStore(self.work / "bed_a" / "farm.db", StoreIdentity(device="device_2")).close()
        self.assertIn("device", str(refused.exception))

    def test_nothing_on_the_root_names(self):
        me = rospy.get_name()
        pubs, subs, services = rosgraph.Master(me).getSystemState()
        for kind, entries in (("published", pubs), ("subscribed", subs), ("served", services)):
            for name, nodes in entries:
                if name.startswith(ROOT_PREFIXES):
                    self.assertEqual(set(nodes) - {me}, set(), f"{name} {kind} in the root namespace by {nodes}")
        params = [p for p in rospy.get_param_names() if p.startswith(ROOT_PREFIXES)]
        self.assertEqual(params, [], "parameters in the root namespace")
        self.assertEqual(self.stray, [], "messages on the root names")
        for ns in BEDS:
            self.assertTrue(wait_for_param(f"/{ns}/farm_view/url", timeout=10), f"no view in {ns}")
        self.assertNotEqual(rospy.get_param("/bed_a/farm_view/url"), rospy.get_param("/bed_b/farm_view/url"),
                            "the two views share one port")


if __name__ == "__main__":
    rostest.rosrun("farmbot_rosplan", "two_farms", TwoFarmsTest, sys.argv)
