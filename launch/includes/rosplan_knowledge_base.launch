<?xml version="1.0"?>
<!-- The knowledge base: loads domain_path and, when given, problem_path as the initial state. -->
<launch>
  <!-- true (farm.launch): this node's death ends the launch, and farm_launch names it -->
  <arg name="required" default="false" />
  <arg name="domain_path" />
  <arg name="problem_path" default="" />
  <!-- the farm store (README, "State that survives a restart"): "" = none -->
  <arg name="state_db" default="" />
  <arg name="resume" default="false" />
  <node name="rosplan_knowledge_base" pkg="farmbot_rosplan" type="rosplan_knowledge_base" respawn="false" required="$(arg required)" output="screen">
    <param name="domain_path" value="$(arg domain_path)" />
    <param name="problem_path" value="$(arg problem_path)" />
    <param name="state_db" value="$(arg state_db)" />
    <param name="resume" value="$(arg resume)" />
  </node>
</launch>
