<?xml version="1.0"?>
<!-- The simple plan dispatcher: publishes ~action_dispatch, listens on ~action_feedback. -->
<launch>
  <!-- true (farm.launch): this node's death ends the launch, and farm_launch names it -->
  <arg name="required" default="false" />
  <arg name="knowledge_base" default="rosplan_knowledge_base" />
  <arg name="action_timeout" default="120" />
  <node name="rosplan_plan_dispatcher" pkg="farmbot_rosplan" type="rosplan_plan_dispatcher" respawn="false" required="$(arg required)" output="screen">
    <param name="knowledge_base" value="$(arg knowledge_base)" />
    <param name="plan_topic" value="rosplan_parsing_interface/complete_plan" />
    <param name="action_timeout" value="$(arg action_timeout)" />
  </node>
</launch>
