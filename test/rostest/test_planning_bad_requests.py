#!/usr/bin/env python3
"""Bad requests are refused with a reason, keep every node up and change nothing."""
import json
import os
import tempfile
import time

import rosnode
import rospy
import rostest

from farmbot_rosplan.msg import PlannerStatus
from test_planning_helpers import PlanningCase, fact_yaml, rosservice, state, update_array_yaml

ADD, ADD_GOAL = 0, 1
NODES = ["/rosplan_knowledge_base", "/rosplan_problem_interface", "/rosplan_planner_interface",
         "/rosplan_parsing_interface", "/rosplan_plan_dispatcher"]
SLEEPER = "sleeper"     # the stub planners of planning_bad_requests.test's planner_commands


class BadRequests(PlanningCase):
    action_interface = None   # planning_bad_requests.test runs none: nothing here is dispatched

    @classmethod
    def setUpClass(cls):
        super().setUpClass()
        cls.initial = state()

    def tearDown(self):
        for node in NODES:
            self.assertTrue(rosnode.rosnode_ping(node, max_count=1), f"{node} is down")

    def assert_refused(self, update_yaml, reason):
        code, out = rosservice("/rosplan_knowledge_base/update", update_yaml)
        self.assertEqual(code, 0, out)
        self.assertFalse(out["success"])
        self.assertIn(reason, out["message"])
        self.assertEqual(state(), self.initial)

    def test_unknown_predicate(self):
        self.assert_refused(f"{{update_type: {ADD}, knowledge: {fact_yaml('farmbot-att', ('x', 'home'))}}}",
                            "unknown predicate 'farmbot-att'")

    def test_wrong_arity(self):
        self.assert_refused(f"{{update_type: {ADD}, knowledge: {fact_yaml('farmbot-at', ('x', 'home'), ('y', 'posa'))}}}",
                            "farmbot-at takes 1 argument(s)")

    def test_unknown_object(self):
        self.assert_refused(f"{{update_type: {ADD_GOAL}, knowledge: {fact_yaml('watered', ('x', 'pose'), ('p', 'e'))}}}",
                            "unknown object 'pose'")

    def test_update_array_with_one_bad_item_changes_nothing(self):
        items = [fact_yaml("farmbot-at", ("x", "posa")), fact_yaml("farmbot-at", ("x", "mars"))]
        code, out = rosservice("/rosplan_knowledge_base/update_array", update_array_yaml([ADD, ADD], items))
        self.assertFalse(out["success"])
        self.assertIn("update 1", out["message"])
        self.assertEqual(state(), self.initial)

    def test_operator_details_of_an_unknown_operator(self):
        code, out = rosservice("/rosplan_knowledge_base/domain/operator_details", "name: 'fly'")
        self.assertNotEqual(code, 0)
        self.assertIn("unknown operator 'fly'", out)
        code, out = rosservice("/rosplan_knowledge_base/domain/operator_details", "name: 'water_plant'")
        self.assertEqual(code, 0, out)
        self.assertEqual([p["key"] for p in out["op"]["formula"]["typed_parameters"]], ["x", "p"])

    def test_dispatch_with_no_plan(self):
        code, out = rosservice("/rosplan_plan_dispatcher/dispatch_plan")
        self.assertEqual(code, 0, out)
        self.assertFalse(out["success"])
        self.assertIn("no plan", out["message"])
        code, out = rosservice("/rosplan_parsing_interface/parse_plan")
        self.assertNotEqual(code, 0)
        self.assertIn("no planner output", out)
        self.assertEqual(state(), self.initial)

    def plan_with(self, command, use_problem_topic=False):
        problem = rospy.get_param("/rosplan_planner_interface/problem_path")
        code, out = rosservice("/rosplan_planner_interface/planning_server_params",
            f"{{domain_path: '', problem_path: '{problem}', data_path: '', planner_command: \"{command}\", "
            f"use_problem_topic: {str(use_problem_topic).lower()}}}")
        self.assertEqual(code, 0, out)
        status = rospy.wait_for_message("/rosplan_planner_interface/planner_status", PlannerStatus, timeout=60)
        return out, status

    def generate(self):
        code, out = rosservice("/rosplan_problem_interface/problem_generation_server")
        self.assertEqual(code, 0, out)

    def test_a_planner_that_times_out(self):
        self.generate()
        out, status = self.plan_with(SLEEPER)
        self.assertFalse(out["plan_found"])
        self.assertIn("timeout", out["message"])
        self.assertEqual(status.status, "timeout")
        self.assertEqual(state(), self.initial)

    def test_a_planner_command_that_does_not_exist(self):
        self.generate()
        out, status = self.plan_with("missing")
        self.assertFalse(out["plan_found"])
        self.assertIn("not-installed", out["message"])
        self.assertIn("no_such_planner_binary", out["message"])
        self.assertEqual((status.status, status.has_exit_code), ("not-installed", False))

    def test_a_crashing_planner_keeps_its_exit_status(self):
        self.generate()
        out, status = self.plan_with("crasher")
        self.assertFalse(out["plan_found"])
        self.assertEqual((status.status, status.has_exit_code, status.exit_code), ("error", True, 3))
        self.assertIn("exited 3", out["message"])

    # --- issue 12, severe 2: nobody in ------------------------------------------------------
    def planning_params(self, **fields):
        request = {"domain_path": "", "problem_path": "", "data_path": "", "planner_command": "",
                   "use_problem_topic": False, **fields}
        yaml = "{" + ", ".join(f"{k}: {json.dumps(v)}" for k, v in request.items()) + "}"
        code, out = rosservice("/rosplan_planner_interface/planning_server_params", yaml)
        self.assertEqual(code, 0, out)
        self.assertFalse(out["plan_found"])
        return out["message"]

    def test_a_request_cannot_run_a_command_line(self):
        marker = os.path.join(tempfile.gettempdir(), f"farmbot_rosplan_pwned_{os.getpid()}")
        for command in (f"/bin/sh -c 'id > {marker}' DOMAIN PROBLEM", f"touch {marker} DOMAIN PROBLEM", "warp"):
            message = self.planning_params(planner_command=command)
            self.assertIn("is not a planner of this node", message)
            self.assertIn("lama-first", message)         # the known names are listed
            self.assertIn("sleeper", message)
        time.sleep(1.0)
        self.assertFalse(os.path.exists(marker), "a request ran a command line")

    def test_planning_paths_outside_data_path_are_refused(self):
        outside = tempfile.mkdtemp(prefix="farmbot_rosplan_outside_")
        try:
            for field, value in (("problem_path", f"{outside}/new/problem.pddl"), ("data_path", f"{outside}/d/"),
                                 ("domain_path", "/etc/passwd"), ("problem_path", "../../../etc/passwd")):
                message = self.planning_params(**{field: value})
                self.assertIn("outside the node's data_path", message)
                self.assertIn(field, message)
                self.assertNotIn("root:", message)
            self.assertEqual(os.listdir(outside), [])        # nothing written, no directory created
        finally:
            os.rmdir(outside)

    def test_parse_plan_from_file_reads_nothing_outside_data_path(self):
        outside = tempfile.NamedTemporaryFile("w", suffix=".plan", delete=False)
        outside.write("SECRET-FIRST-LINE that is not a plan\n")
        outside.close()
        try:
            for path in (outside.name, "/etc/passwd", "/proc/self/environ", "../../../../etc/hostname"):
                code, out = rosservice("/rosplan_parsing_interface/parse_plan_from_file",
                                       f"plan_path: {json.dumps(path)}")
                self.assertEqual(code, 0, out)
                self.assertFalse(out["plan_parsed"])
                self.assertIn("outside the node's data_path", out["message"])
                self.assertNotIn("SECRET", out["message"])
                self.assertNotIn("root:", out["message"])
        finally:
            os.unlink(outside.name)

    def test_problem_generation_writes_nowhere_outside_data_path(self):
        outside = tempfile.mkdtemp(prefix="farmbot_rosplan_outside_")
        try:
            for path in (f"{outside}/deep/dir/p.pddl", "/etc/farmbot_rosplan_test.pddl"):
                code, out = rosservice("/rosplan_problem_interface/problem_generation_server_params",
                                       f"{{problem_path: {json.dumps(path)}, problem_string_response: false}}")
                self.assertEqual(code, 0, out)
                self.assertFalse(out["problem_generated"])
                self.assertIn("outside the node's data_path", out["message"])
            self.assertEqual(os.listdir(outside), [])
            self.assertFalse(os.path.exists("/etc/farmbot_rosplan_test.pddl"))
            data = rospy.get_param("/rosplan_planner_interface/data_path")
            code, out = rosservice("/rosplan_problem_interface/problem_generation_server_params",
                                   f"{{problem_path: {json.dumps(data + 'sub/p.pddl')}, problem_string_response: false}}")
            self.assertTrue(out["problem_generated"], out)     # inside data_path it works
        finally:
            os.rmdir(outside)

    def test_a_problem_with_no_solution(self):
        # plant b stands at posb: watering it at posa is impossible
        impossible = fact_yaml("watered", ("x", "posa"), ("p", "b"))
        code, out = rosservice("/rosplan_knowledge_base/update", f"{{update_type: {ADD_GOAL}, knowledge: {impossible}}}")
        self.assertTrue(out["success"], out)
        try:
            self.generate()
            code, out = rosservice("/rosplan_planner_interface/planning_server")
            self.assertNotEqual(code, 0)
            self.assertIn("unsolvable", out)
            status = rospy.wait_for_message("/rosplan_planner_interface/planner_status", PlannerStatus, timeout=60)
            self.assertEqual(status.status, "unsolvable")
            self.assertFalse(status.plan_found)
        finally:
            code, out = rosservice("/rosplan_knowledge_base/update", f"{{update_type: 3, knowledge: {impossible}}}")
            self.assertTrue(out["success"], out)
        self.assertEqual(state(), self.initial)


if __name__ == "__main__":
    rostest.rosrun("farmbot_rosplan", "planning_bad_requests", BadRequests)
