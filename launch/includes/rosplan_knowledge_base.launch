<?xml version="1.0"?>
<!-- The knowledge base: loads domain_path and, when given, problem_path as the initial state. -->
<launch>
  <arg name="domain_path" />
  <arg name="problem_path" default="" />
  <node name="rosplan_knowledge_base" pkg="farmbot_rosplan" type="rosplan_knowledge_base" respawn="false" output="screen">
    <param name="domain_path" value="$(arg domain_path)" />
    <param name="problem_path" value="$(arg problem_path)" />
  </node>
</launch>
