#!/usr/bin/env python3
"""rostest node: a plan dispatched through the ROSPlan nodes and the FarmBot
action interface to the simulated FarmBot on mosquitto.

~case (private param) chooses the check:
  scenario2   thesis scenario 2's plan: goal achieved, weeder back in its slot,
              watering nozzle mounted (pin 63 reads 0), every plant's moisture raised
  soil_check  a soil-check plan: the KB holds the sensed need-water / not-need-water
  estop       an e-stop during a move: the dispatch fails cleanly with the reason, the KB says stoppos
  start_sync  scenario 1's KB (no tool) with the weeder on the device: synced at start, the KB
              carries the weeder, and a plan that puts it down and picks up the nozzle runs
"""
import os
import tempfile
import threading
import time

import rospy
import rostest

from farmbot_rosplan import srv as fs
from farmbot_rosplan.farmbot import celery
from farmbot_rosplan.farmbot.client import BrokerConfig, FarmbotClient
from farmbot_rosplan.farmbot.constants import CLIENT_ROLE
from farmbot_rosplan.ros.mqtt_broker import broker_login
from farmbot_rosplan.sim.garden_topic import read_garden
from rostest_base import RostestCase, plan_text, wait_for_param
from test_planning_helpers import propositions

TIMEOUT = 240.0
SCENARIO2_PLAN = plan_text("scenario2")
SOIL_CHECK_PLAN = plan_text("soil-check")
ESTOP_PLAN = plan_text("long-move")
PLANTS = {"posa": (1000.0, 450.0), "posb": (2000.0, 450.0), "posc": (3000.0, 450.0), "posd": (4000.0, 450.0)}


class FarmbotDispatchTest(RostestCase):
    node_name = "farmbot_dispatch_test"
    services = ("/rosplan_parsing_interface/parse_plan_from_file", "/rosplan_plan_dispatcher/dispatch_plan")
    action_interface = "farmbot_action"
    timeout = TIMEOUT

    @classmethod
    def setUpClass(cls):
        super().setUpClass()
        port = wait_for_param("/mqtt_broker/port", TIMEOUT)
        assert port, "the mqtt_broker node never published its port"
        username, password = broker_login(CLIENT_ROLE)       # the farm's broker admits only its parties
        cls.client = FarmbotClient(BrokerConfig(port=int(port), username=username, password=password),
                                   request_timeout=60).connect(timeout=60)
        cls.parse = rospy.ServiceProxy("/rosplan_parsing_interface/parse_plan_from_file", fs.ParsingService)
        cls.dispatch = rospy.ServiceProxy("/rosplan_plan_dispatcher/dispatch_plan", fs.DispatchService)

    @classmethod
    def tearDownClass(cls):
        cls.client.close()

    def run_plan(self, text):
        plans = rospy.get_param("/rosplan_parsing_interface/data_path")   # the only place it reads from
        os.makedirs(plans, exist_ok=True)
        with tempfile.NamedTemporaryFile("w", suffix=".plan", dir=plans, delete=False) as f:
            f.write(text)
        try:
            answer = self.parse(f.name)
            self.assertTrue(answer.plan_parsed, answer.message)
        finally:
            os.unlink(f.name)
        deadline = time.monotonic() + 60
        while True:  # the latched complete_plan may reach the dispatcher a moment later
            result = self.dispatch()
            if result.success or "no plan received" not in result.message or time.monotonic() > deadline:
                return result
            time.sleep(0.5)

    def sim_tree(self):
        """The status's ``sim`` with the simulated garden's plants, which the status leaves out
        (asked for on ``sim_garden_get``, issue 20)."""
        return dict(self.client.read_status()["sim"], **read_garden(self.client.config))

    def test_case(self):
        case = rospy.get_param("~case")
        getattr(self, f"check_{case}")()

    def check_scenario2(self):
        before = {(p["x"], p["y"]): p["moisture"] for p in self.sim_tree()["plants"]}
        self.assertEqual(set(before), set(PLANTS.values()))
        result = self.run_plan(SCENARIO2_PLAN)
        self.assertTrue(result.success, result.message)
        self.assertTrue(result.goal_achieved, result.message)
        tree = self.sim_tree()
        self.assertEqual(tree["mounted_tool"], "Watering Nozzle")     # the weeder is in its slot
        self.assertEqual(self.client.read_pin(63), 0.0)
        after = {(p["x"], p["y"]): p["moisture"] for p in tree["plants"]}
        for xy in PLANTS.values():
            self.assertGreater(after[xy], before[xy] + 5.0, f"plant at {xy} was not watered")
        watered = {args for name, args, neg in propositions("watered")}
        self.assertEqual(watered, {("posa", "a"), ("posb", "b"), ("posc", "c"), ("posd", "d")})

    def check_soil_check(self):
        # Every plant starts at 20 % (< 50). Stage two wet plants through the
        # device protocol itself, then put the weeder back as the KB expects.
        c = self.client
        c.dismount_tool(timeout=TIMEOUT)
        c.mount_tool("Watering Nozzle", timeout=TIMEOUT)
        for pos, waterings in (("posb", 5), ("posd", 4)):
            x, y = PLANTS[pos]
            c.move_absolute(x, y, 0, timeout=TIMEOUT)
            for _ in range(waterings):     # the valve meters its open time (issue 21): 2 s, +10 %
                c.request(celery.write_pin(8, 1), celery.wait(2000), celery.write_pin(8, 0), timeout=TIMEOUT)
        c.dismount_tool(timeout=TIMEOUT)
        c.mount_tool("Weeder", timeout=TIMEOUT)
        c.move_absolute(0, 0, 0, timeout=TIMEOUT)
        result = self.run_plan(SOIL_CHECK_PLAN)
        self.assertTrue(result.success, result.message)
        self.assertTrue(result.goal_achieved, result.message)
        need = {args for name, args, neg in propositions("need-water")}
        dry = {args for name, args, neg in propositions("not-need-water")}
        self.assertEqual(need, {("posa", "a"), ("posc", "c")})
        self.assertEqual(dry, {("posb", "b"), ("posd", "d")})
        readings = self.moisture_by_position()
        self.assertTrue(readings["posa"] < 50 < readings["posd"] < readings["posb"], readings)

    def moisture_by_position(self):
        plants = {(p["x"], p["y"]): p["moisture"] for p in self.sim_tree()["plants"]}
        return {pos: plants[xy] for pos, xy in PLANTS.items()}

    def check_estop(self):
        result = {}
        t = threading.Thread(target=lambda: result.update(r=self.run_plan(ESTOP_PLAN)), daemon=True)
        t.start()
        deadline = time.monotonic() + TIMEOUT
        def away():   # well under way: 300 mm from home (the move is 4 m)
            status = self.client.status() or {}
            pos = status.get("location_data", {}).get("position", {})
            return status.get("informational_settings", {}).get("busy") and pos.get("x", 0) >= 300

        while not away():
            self.assertLess(time.monotonic(), deadline, "the move never started")
            time.sleep(0.05)
        self.client.emergency_lock()
        t.join(timeout=TIMEOUT)
        self.assertFalse(t.is_alive(), "dispatch_plan did not return after the e-stop")
        r = result["r"]
        self.assertFalse(r.success)
        self.assertFalse(r.goal_achieved)
        self.assertIn("Emergency locked", r.message)
        tree = self.client.read_status()
        self.assertTrue(tree["informational_settings"]["locked"])
        self.assertEqual(tree["pins"]["8"]["value"], 0.0)            # the water never came on
        # the move's effects were not applied: the KB records where the gantry stopped
        at = {args for name, args, neg in propositions("farmbot-at")}
        self.assertEqual(at, {("stoppos",)})
        self.assertIn("farmbot-at stoppos", r.message)
        self.client.emergency_unlock()
        r = self.run_plan("(move stoppos posd)\n")   # a plan from there goes on
        self.assertTrue(r.success, r.message)
        self.assertEqual({args for name, args, neg in propositions("farmbot-at")}, {("posd",)})

    def check_start_sync(self):
        run_id = rospy.get_param("/run_id")
        deadline = time.monotonic() + TIMEOUT
        while rospy.get_param("/farmbot_action_interface/synced", None) != run_id:
            self.assertLess(time.monotonic(), deadline, "the action interface never set ~synced")
            time.sleep(0.1)
        self.assertEqual({args for name, args, neg in propositions("carry-tool")}, {("weeder",)})
        self.assertEqual({args for name, args, neg in propositions("tool-mount-free")}, set())
        r = self.run_plan(plan_text("scenario2", first=4))
        self.assertTrue(r.success, r.message)
        self.assertEqual(self.client.read_pin(63), 0.0)
        self.assertEqual(self.sim_tree()["mounted_tool"], "Watering Nozzle")


if __name__ == "__main__":
    rostest.rosrun("farmbot_rosplan", "farmbot_dispatch", FarmbotDispatchTest)
