<?xml version="1.0"?>
<!-- test/test_shutdown.py: the planning system and the APP controller with no action
     interface, so the first dispatched action never answers (a stuck dispatch). -->
<launch>
  <arg name="work" />
  <include file="$(find farmbot_rosplan)/launch/planning_system.launch">
    <arg name="domain_path" value="$(find farmbot_rosplan)/pddl/domain-classical.pddl" />
    <arg name="problem_path" value="$(find farmbot_rosplan)/pddl/problems/scenario1.pddl" />
    <arg name="autom_gen_problem_path" value="$(arg work)/problem.pddl" />
    <arg name="data_path" value="$(arg work)/" />
    <arg name="planner" value="ff" />
    <arg name="planner_time_limit" value="10" />
    <arg name="action_timeout" value="600" />
  </include>
  <include file="$(find farmbot_rosplan)/launch/includes/app_controller.launch">
    <arg name="app_path" value="$(find farmbot_rosplan)/test/rostest/data/app_unreachable.json" />
    <arg name="domain_path" value="$(find farmbot_rosplan)/pddl/domain-classical.pddl" />
    <arg name="problem_path" value="$(find farmbot_rosplan)/pddl/problems/scenario1.pddl" />
    <arg name="planner" value="ff" />
    <arg name="planner_time_limit" value="10" />
    <arg name="max_replans" value="2" />
    <arg name="transitions" value="2" />
    <arg name="report_path" value="$(arg work)/report.json" />
  </include>
</launch>
