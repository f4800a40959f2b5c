#!/usr/bin/env python3
"""The ROSPlan tutorial sequence, as a user types it, on thesis scenario 2.

Load scenario 2's world (the KB's problem_path), replace its goals with update_array,
problem_generation_server, planning_server, parse_plan, dispatch_plan -> success and
goal_achieved; every plant watered and the weeder back in its rack. Then the same
with dispatch_plan_action through actionlib, after a reset.
"""
import shutil

import actionlib
import rospy
import rostest

from farmbot_rosplan.msg import NonBlockingDispatchAction, NonBlockingDispatchGoal
from rostest_base import PLANS
from test_planning_helpers import (WATERED_GOALS, PlanningCase, complete_plan, fact_yaml, propositions,
                                   rosservice, update_array_yaml)

ADD_GOAL, REMOVE_GOAL = 1, 3


class TutorialSequence(PlanningCase):
    def check_garden_done(self):
        watered = {args for _, args, neg in propositions("watered") if not neg}
        self.assertEqual(watered, {("posa", "a"), ("posb", "b"), ("posc", "c"), ("posd", "d")})
        self.assertIn(("tool-at", ("weederpos", "weeder"), False), propositions("tool-at"))
        self.assertNotIn(("carry-tool", ("weeder",), False), propositions("carry-tool"))

    def test_1_rosservice_sequence(self):
        code, out = rosservice("/rosplan_knowledge_base/update_array",
                               update_array_yaml([REMOVE_GOAL], ["{knowledge_type: 1, attribute_name: ''}"]))
        self.assertEqual((code, out["success"]), (0, True), out)
        code, out = rosservice("/rosplan_knowledge_base/state/goals", "predicate_name: ''")
        self.assertEqual(out["attributes"], [])
        goals = [fact_yaml(name, *pairs) for name, *pairs in WATERED_GOALS]
        code, out = rosservice("/rosplan_knowledge_base/update_array", update_array_yaml([ADD_GOAL] * 4, goals))
        self.assertEqual((code, out["success"], out["message"]), (0, True, ""), out)
        code, out = rosservice("/rosplan_knowledge_base/state/goals", "predicate_name: ''")
        self.assertEqual(len(out["attributes"]), 4)

        self.generate_plan_parse()
        code, out = rosservice("/rosplan_plan_dispatcher/dispatch_plan")
        self.assertEqual(code, 0, out)
        self.assertTrue(out["success"], out)
        self.assertTrue(out["goal_achieved"], out)
        self.check_garden_done()

    def test_2_dispatch_plan_action(self):
        code, out = rosservice("/rosplan_knowledge_base/reset")
        self.assertTrue(out["success"], out)
        self.assertEqual({args for _, args, neg in propositions("watered") if not neg}, set())
        self.assertIn(("carry-tool", ("weeder",), False), propositions("carry-tool"))
        self.generate_plan_parse()
        client = actionlib.SimpleActionClient("/rosplan_plan_dispatcher/dispatch_plan_action",
                                              NonBlockingDispatchAction)
        self.assertTrue(client.wait_for_server(rospy.Duration(60)))
        client.send_goal(NonBlockingDispatchGoal())
        self.assertTrue(client.wait_for_result(rospy.Duration(240)), "no result from dispatch_plan_action")
        result = client.get_result()
        self.assertTrue(result.success, result.message)
        self.assertTrue(result.goal_achieved, result.message)
        self.assertEqual(client.get_state(), actionlib.GoalStatus.SUCCEEDED)
        self.check_garden_done()

    def test_3_generated_problem_has_the_kb_state(self):
        code, out = rosservice("/rosplan_problem_interface/problem_generation_server_params",
                               "{problem_path: '', problem_string_response: true}")
        self.assertTrue(out["problem_generated"], out)
        text = out["problem_string"]
        self.assertIn("(define (problem task) (:domain classical-domain-farmbot)", text)
        self.assertIn("(watered posa a)", text)          # the state after the dispatch
        self.assertNotIn("weeder -", text)                # constants are not repeated as objects

    def test_4_start_planning_action_and_parse_plan_from_file(self):
        from farmbot_rosplan.msg import PlanAction, PlanGoal
        code, out = rosservice("/rosplan_knowledge_base/reset")
        self.assertTrue(out["success"], out)
        code, out = rosservice("/rosplan_problem_interface/problem_generation_server")
        self.assertEqual(code, 0, out)
        client = actionlib.SimpleActionClient("/rosplan_planner_interface/start_planning", PlanAction)
        self.assertTrue(client.wait_for_server(rospy.Duration(60)))
        client.send_goal(PlanGoal(use_problem_topic=True))
        self.assertTrue(client.wait_for_result(rospy.Duration(240)))
        result = client.get_result()
        self.assertEqual((result.result_status, result.plan_found), ("solved", True), result.message)

        data_path = rospy.get_param("/rosplan_planner_interface/data_path")
        code, out = rosservice("/rosplan_parsing_interface/parse_plan_from_file", f"plan_path: '{data_path}plan.pddl'")
        self.assertEqual((code, out["plan_parsed"]), (0, True), out)
        plan = complete_plan()
        self.assertEqual([a.action_id for a in plan], list(range(len(plan))))
        water = [a for a in plan if a.name == "water_plant"]
        self.assertEqual(len(water), 4)
        self.assertEqual([kv.key for kv in water[0].parameters], ["x", "p"])
        ff_output = f"{data_path}ff-output.txt"   # a planner's whole standard output parses too
        shutil.copyfile(PLANS / "ff-two-steps.stdout", ff_output)
        code, out = rosservice("/rosplan_parsing_interface/parse_plan_from_file", f"plan_path: '{ff_output}'")
        self.assertEqual((code, out["plan_parsed"]), (0, True), out)
        plan = complete_plan()
        self.assertEqual([(a.name, [kv.key for kv in a.parameters]) for a in plan],
                         [("move", ["x", "y"]), ("put_down_tool", ["x", "t", "tr"])])
        code, out = rosservice("/rosplan_parsing_interface/parse_plan_from_file", "plan_path: '/nonexistent/plan'")
        self.assertEqual((code, out["plan_parsed"]), (0, False), out)
        self.assertIn("/nonexistent/plan", out["message"])


if __name__ == "__main__":
    rostest.rosrun("farmbot_rosplan", "planning_tutorial", TutorialSequence)
