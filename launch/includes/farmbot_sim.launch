<?xml version="1.0"?>
<!-- The simulated FarmBot on the MQTT broker (mqtt_port 0 = the mqtt_broker node's port). -->
<launch>
  <arg name="garden" default="small" />
  <arg name="plants" default="none" />
  <arg name="mounted_tool" default="" />
  <arg name="device" default="device_1" />
  <arg name="mqtt_host" default="127.0.0.1" />
  <arg name="mqtt_port" default="0" />
  <arg name="time_scale" default="1.0" />
  <arg name="seed" default="0" />
  <!-- the garden model's values: "" = the model's own (sim/garden_state.py, the thesis's) -->
  <arg name="moisture_initial" default="" />
  <arg name="moisture_loss_per_second" default="" />
  <arg name="moisture_per_watering" default="" />
  <arg name="weed_period" default="" />
  <arg name="weed_spawn_probability" default="" />
  <arg name="weed_spawn_radius" default="" />
  <arg name="state_db" default="" />
  <arg name="resume" default="false" />
  <node name="farmbot_sim" pkg="farmbot_rosplan" type="farmbot_sim_node" respawn="false" output="screen">
    <param name="garden" value="$(arg garden)" />
    <param name="plants" value="$(arg plants)" />
    <param name="mounted_tool" value="$(arg mounted_tool)" />
    <param name="device" value="$(arg device)" />
    <param name="mqtt_host" value="$(arg mqtt_host)" />
    <param name="mqtt_port" value="$(arg mqtt_port)" />
    <param name="time_scale" value="$(arg time_scale)" type="str" />
    <param name="seed" value="$(arg seed)" />
    <param if="$(eval arg('moisture_initial') != '')" name="moisture_initial" value="$(arg moisture_initial)" />
    <param if="$(eval arg('moisture_loss_per_second') != '')" name="moisture_loss_per_second" value="$(arg moisture_loss_per_second)" />
    <param if="$(eval arg('moisture_per_watering') != '')" name="moisture_per_watering" value="$(arg moisture_per_watering)" />
    <param if="$(eval arg('weed_period') != '')" name="weed_period" value="$(arg weed_period)" />
    <param if="$(eval arg('weed_spawn_probability') != '')" name="weed_spawn_probability" value="$(arg weed_spawn_probability)" />
    <param if="$(eval arg('weed_spawn_radius') != '')" name="weed_spawn_radius" value="$(arg weed_spawn_radius)" />
    <param name="state_db" value="$(arg state_db)" />
    <param name="resume" value="$(arg resume)" />
  </node>
</launch>
