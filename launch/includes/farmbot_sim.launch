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
  <arg name="moisture_initial" default="20.0" />
  <arg name="moisture_loss_per_second" default="0.02" />
  <arg name="moisture_per_watering" default="10.0" />
  <arg name="weed_period" default="20.0" />
  <arg name="weed_spawn_probability" default="0.1" />
  <arg name="weed_spawn_radius" default="100.0" />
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
    <param name="moisture_initial" value="$(arg moisture_initial)" />
    <param name="moisture_loss_per_second" value="$(arg moisture_loss_per_second)" />
    <param name="moisture_per_watering" value="$(arg moisture_per_watering)" />
    <param name="weed_period" value="$(arg weed_period)" />
    <param name="weed_spawn_probability" value="$(arg weed_spawn_probability)" />
    <param name="weed_spawn_radius" value="$(arg weed_spawn_radius)" />
    <param name="state_db" value="$(arg state_db)" />
    <param name="resume" value="$(arg resume)" />
  </node>
</launch>
