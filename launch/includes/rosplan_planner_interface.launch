<?xml version="1.0"?>
<!-- The planner interface: a planner adapter by name, or ROSPlan's planner_command (DOMAIN, PROBLEM). -->
<launch>
  <!-- true (farm.launch): this node's death ends the launch, and farm_launch names it -->
  <arg name="required" default="false" />
  <arg name="domain_path" />
  <arg name="problem_path" />
  <arg name="data_path" default="/tmp/farmbot_rosplan/" />
  <arg name="use_problem_topic" default="true" />
  <arg name="planner" default="lama-first" />
  <arg name="planner_command" default="" />
  <!-- more command lines by name, as YAML ({name: "cmd DOMAIN PROBLEM"}); requests may name them -->
  <arg name="planner_commands" default="{}" />
  <!-- "" = the nodes' one default (farmbot_rosplan.params.PLANNER_TIME_LIMIT, 5 s) -->
  <arg name="planner_time_limit" default="" />
  <arg name="validate" default="true" />
  <!-- the route optimiser after the planner (docs/routes.md): kept only when valid and cheaper -->
  <arg name="route_optimizer" default="true" />
  <!-- the garden whose distances it uses on a problem without move-distance values (classical) -->
  <arg name="route_garden" default="" />
  <node name="rosplan_planner_interface" pkg="farmbot_rosplan" type="rosplan_planner_interface" respawn="false" required="$(arg required)" output="screen">
    <param name="domain_path" value="$(arg domain_path)" />
    <param name="problem_path" value="$(arg problem_path)" />
    <param name="data_path" value="$(arg data_path)" />
    <param name="use_problem_topic" value="$(arg use_problem_topic)" />
    <param name="problem_topic" value="rosplan_problem_interface/problem_instance" />
    <param name="planner" value="$(arg planner)" />
    <param name="planner_command" value="$(arg planner_command)" />
    <rosparam param="planner_commands" subst_value="true">$(arg planner_commands)</rosparam>
    <param if="$(eval arg('planner_time_limit') != '')" name="planner_time_limit" value="$(arg planner_time_limit)" />
    <param name="validate" value="$(arg validate)" />
    <param name="route_optimizer" value="$(arg route_optimizer)" />
    <param name="route_garden" value="$(arg route_garden)" />
  </node>
</launch>
