<?xml version="1.0"?>
<!-- A simulated action interface: serves action_names (default every operator); fails as told. -->
<launch>
  <arg name="knowledge_base" default="rosplan_knowledge_base" />
  <arg name="duration" default="0.0" />
  <arg name="failure_probability" default="0.0" />
  <arg name="fail_on" default="" />
  <arg name="action_names" default="" />
  <arg name="node_name" default="sim_action_interface" />
  <node name="$(arg node_name)" pkg="farmbot_rosplan" type="sim_action_interface" respawn="false" output="screen">
    <param name="knowledge_base" value="$(arg knowledge_base)" />
    <param name="action_dispatch_topic" value="rosplan_plan_dispatcher/action_dispatch" />
    <param name="action_feedback_topic" value="rosplan_plan_dispatcher/action_feedback" />
    <param name="duration" value="$(arg duration)" />
    <param name="failure_probability" value="$(arg failure_probability)" />
    <param name="fail_on" value="$(arg fail_on)" />
    <param name="action_names" value="$(arg action_names)" />
  </node>
</launch>
