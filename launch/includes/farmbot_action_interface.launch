<?xml version="1.0"?>
<!-- The FarmBot action interface: dispatched actions -> FarmBot commands over MQTT.
     sim:=false logs in to a real FarmBot account with credentials from the environment
     (FARMBOT_TOKEN, or FARMBOT_EMAIL + FARMBOT_PASSWORD, or FARMBOT_CREDENTIALS): never here. -->
<launch>
  <!-- true (farm.launch): this node's death ends the launch, and farm_launch names it -->
  <arg name="required" default="false" />
  <!-- "" = the node's own default (its table in farmbot/ or view/node_params.py: the garden
       paths.DEFAULT_GARDEN, the device's values FarmbotActionConfig's) -->
  <arg name="garden" default="" />
  <arg name="domain_path" default="" />
  <arg name="device" default="device_1" />
  <arg name="sim" default="true" />
  <arg name="mqtt_host" default="127.0.0.1" />
  <arg name="mqtt_port" default="0" />
  <arg name="knowledge_base" default="rosplan_knowledge_base" />
  <arg name="moisture_threshold" default="" />
  <arg name="watering_ms" default="" />
  <arg name="move_timeout" default="" />
  <arg name="command_timeout" default="" />
  <arg name="state_db" default="" />
  <arg name="resume" default="false" />
  <node name="farmbot_action_interface" pkg="farmbot_rosplan" type="farmbot_action_interface" respawn="false" required="$(arg required)" output="screen">
    <param if="$(eval arg('garden') != '')" name="garden" value="$(arg garden)" />
    <param name="domain_path" value="$(arg domain_path)" />
    <param name="device" value="$(arg device)" />
    <param name="sim" value="$(arg sim)" />
    <param name="mqtt_host" value="$(arg mqtt_host)" />
    <param name="mqtt_port" value="$(arg mqtt_port)" />
    <param name="knowledge_base" value="$(arg knowledge_base)" />
    <param name="action_dispatch_topic" value="rosplan_plan_dispatcher/action_dispatch" />
    <param name="action_feedback_topic" value="rosplan_plan_dispatcher/action_feedback" />
    <param if="$(eval arg('moisture_threshold') != '')" name="moisture_threshold" value="$(arg moisture_threshold)" />
    <param if="$(eval arg('watering_ms') != '')" name="watering_ms" value="$(arg watering_ms)" />
    <param if="$(eval arg('move_timeout') != '')" name="move_timeout" value="$(arg move_timeout)" />
    <param if="$(eval arg('command_timeout') != '')" name="command_timeout" value="$(arg command_timeout)" />
    <param name="state_db" value="$(arg state_db)" />
    <param name="resume" value="$(arg resume)" />
  </node>
</launch>
