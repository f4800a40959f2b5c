<?xml version="1.0"?>
<!-- The planning system with ROSPlan's arguments (interfaced_planning_system.launch), plus
     planner (an adapter name) and planner_time_limit; planner_command, when set, wins over planner.
     sim_actions:=true adds the simulated action interface (every operator succeeds at once). -->
<launch>
  <arg name="domain_path" default="$(find farmbot_rosplan)/pddl/domain-classical.pddl" />
  <arg name="problem_path" default="" />
  <arg name="autom_gen_problem_path" default="/tmp/farmbot_rosplan/problem.pddl" />
  <arg name="data_path" default="/tmp/farmbot_rosplan/" />
  <arg name="use_problem_topic" default="true" />
  <arg name="planner_command" default="" />
  <arg name="planner_commands" default="{}" />
  <arg name="planner" default="lama-first" />
  <!-- "" = the nodes' one default (farmbot_rosplan.params.PLANNER_TIME_LIMIT, 5 s) -->
  <arg name="planner_time_limit" default="" />
  <!-- the route optimiser after the planner (docs/routes.md) -->
  <arg name="route" default="true" />
  <!-- the garden whose distances the optimiser uses on a classical problem ("" = none) -->
  <arg name="route_garden" default="" />
  <arg name="action_timeout" default="120" />
  <arg name="sim_actions" default="false" />
  <arg name="sim_fail_on" default="" />
  <!-- the KB's store (farm.launch sets them): "" = none -->
  <arg name="state_db" default="" />
  <arg name="resume" default="false" />
  <!-- true (farm.launch): a planning node's death ends the launch instead of leaving the run waiting -->
  <arg name="required" default="false" />

  <include file="$(find farmbot_rosplan)/launch/includes/rosplan_knowledge_base.launch">
    <arg name="required" value="$(arg required)" />
    <arg name="domain_path" value="$(arg domain_path)" />
    <arg name="problem_path" value="$(arg problem_path)" />
    <arg name="state_db" value="$(arg state_db)" />
    <arg name="resume" value="$(arg resume)" />
  </include>
  <include file="$(find farmbot_rosplan)/launch/includes/rosplan_problem_interface.launch">
    <arg name="required" value="$(arg required)" />
    <arg name="domain_path" value="$(arg domain_path)" />
    <arg name="problem_path" value="$(arg autom_gen_problem_path)" />
    <arg name="data_path" value="$(arg data_path)" />
  </include>
  <include file="$(find farmbot_rosplan)/launch/includes/rosplan_planner_interface.launch">
    <arg name="required" value="$(arg required)" />
    <arg name="domain_path" value="$(arg domain_path)" />
    <arg name="problem_path" value="$(arg autom_gen_problem_path)" />
    <arg name="data_path" value="$(arg data_path)" />
    <arg name="use_problem_topic" value="$(arg use_problem_topic)" />
    <arg name="planner" value="$(arg planner)" />
    <arg name="planner_command" value="$(arg planner_command)" />
    <arg name="planner_commands" value="$(arg planner_commands)" />
    <arg name="planner_time_limit" value="$(arg planner_time_limit)" />
    <arg name="route_optimizer" value="$(arg route)" />
    <arg name="route_garden" value="$(arg route_garden)" />
  </include>
  <include file="$(find farmbot_rosplan)/launch/includes/rosplan_parsing_interface.launch">
    <arg name="required" value="$(arg required)" />
    <arg name="data_path" value="$(arg data_path)" />
  </include>
  <include file="$(find farmbot_rosplan)/launch/includes/rosplan_plan_dispatcher.launch">
    <arg name="required" value="$(arg required)" />
    <arg name="action_timeout" value="$(arg action_timeout)" />
  </include>
  <include if="$(arg sim_actions)" file="$(find farmbot_rosplan)/launch/includes/sim_action_interface.launch">
    <arg name="fail_on" value="$(arg sim_fail_on)" />
  </include>
</launch>
