<?xml version="1.0"?>
<!-- The live view: the garden, the program, the plan and the run's figures in a browser.
     It only listens (topics, the KB, the device's MQTT status); it prints its URL at start.
     port 0 = a free port; the address is also in the /farm_view/url parameter. -->
<launch>
  <arg name="host" default="127.0.0.1" />
  <arg name="port" default="8080" />
  <!-- "" = the node's own default (its table in farmbot/ or view/node_params.py: the garden
       paths.DEFAULT_GARDEN, the device's values FarmbotActionConfig's) -->
  <arg name="garden" default="" />
  <arg name="device" default="device_1" />
  <arg name="sim" default="true" />
  <arg name="mqtt_host" default="127.0.0.1" />
  <arg name="mqtt_port" default="0" />
  <arg name="moisture_threshold" default="" />
  <arg name="route_before_topic" default="" />
  <node name="farm_view" pkg="farmbot_rosplan" type="farm_view" respawn="false" output="screen">
    <param name="host" value="$(arg host)" />
    <param name="port" value="$(arg port)" />
    <param if="$(eval arg('garden') != '')" name="garden" value="$(arg garden)" />
    <param name="device" value="$(arg device)" />
    <param name="sim" value="$(arg sim)" />
    <param name="mqtt_host" value="$(arg mqtt_host)" />
    <param name="mqtt_port" value="$(arg mqtt_port)" />
    <param if="$(eval arg('moisture_threshold') != '')" name="moisture_threshold" value="$(arg moisture_threshold)" />
    <param name="route_before_topic" value="$(arg route_before_topic)" />
  </node>
</launch>
