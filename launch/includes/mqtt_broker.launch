<?xml version="1.0"?>
<!-- A private mosquitto on loopback; port 0 = a free one, published as /mqtt_broker/port. -->
<launch>
  <arg name="port" default="0" />
  <arg name="host" default="127.0.0.1" />
  <node name="mqtt_broker" pkg="farmbot_rosplan" type="mqtt_broker" respawn="false" output="screen">
    <param name="port" value="$(arg port)" />
    <param name="host" value="$(arg host)" />
  </node>
</launch>
