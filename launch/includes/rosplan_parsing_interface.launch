<?xml version="1.0"?>
<!-- The plan parser: planner_output -> complete_plan (parameter keys from the KB's operator details). -->
<launch>
  <!-- true (farm.launch): this node's death ends the launch, and farm_launch names it -->
  <arg name="required" default="false" />
  <arg name="knowledge_base" default="rosplan_knowledge_base" />
  <arg name="data_path" default="" />
  <node name="rosplan_parsing_interface" pkg="farmbot_rosplan" type="rosplan_parsing_interface" respawn="false" required="$(arg required)" output="screen">
    <param name="knowledge_base" value="$(arg knowledge_base)" />
    <param name="planner_topic" value="rosplan_planner_interface/planner_output" />
    <param name="plan_path" value="$(eval arg('data_path').rstrip('/') + '/plan.pddl' if arg('data_path') else '')" />
    <!-- parse_plan_from_file reads only files under it -->
    <param name="data_path" value="$(arg data_path)" />
  </node>
</launch>
