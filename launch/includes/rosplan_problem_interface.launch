<?xml version="1.0"?>
<!-- The problem interface: writes the KB's state to problem_path and publishes it latched. -->
<launch>
  <!-- true (farm.launch): this node's death ends the launch, and farm_launch names it -->
  <arg name="required" default="false" />
  <arg name="domain_path" />
  <arg name="problem_path" />
  <arg name="knowledge_base" default="rosplan_knowledge_base" />
  <!-- a request's problem_path must lie under it ("" = the directory of problem_path) -->
  <arg name="data_path" default="" />
  <node name="rosplan_problem_interface" pkg="farmbot_rosplan" type="rosplan_problem_interface" respawn="false" required="$(arg required)" output="screen">
    <param name="domain_path" value="$(arg domain_path)" />
    <param name="problem_path" value="$(arg problem_path)" />
    <param name="knowledge_base" value="$(arg knowledge_base)" />
    <param name="data_path" value="$(arg data_path)" />
  </node>
</launch>
