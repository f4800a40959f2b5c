<?xml version="1.0"?>
<!-- The APP controller: goal reasoning and online plan realization over the planning system.
     required: when it finishes (or dies) the whole launch ends. -->
<launch>
  <!-- required by the node ("" = not set: it refuses to start, naming it); farm.launch sets them in params.yaml -->
  <arg name="app_path" default="" />
  <arg name="domain_path" default="" />
  <arg name="problem_path" default="" />
  <arg name="transitions" default="21" />
  <arg name="planner" default="lama" />
  <arg name="fallback_planner" default="lama-first" />
  <!-- "" = the nodes' one default (farmbot_rosplan.params.PLANNER_TIME_LIMIT, 5 s) -->
  <arg name="planner_time_limit" default="" />
  <arg name="max_replans" default="2" />
  <arg name="wait_for_applicable" default="0" />
  <arg name="time_scale" default="1" />
  <arg name="report_path" default="" />
  <arg name="shutdown_on_finish" default="true" />
  <arg name="state_db" default="" />
  <arg name="resume" default="false" />
  <!-- on resume: wait until this parameter holds this launch's /run_id (the device sync is done) -->
  <arg name="sync_param" default="" />
  <!-- on SIGINT/SIGTERM: seconds the action in progress has to finish (README, "Runs without end") -->
  <arg name="stop_grace" default="8" />
  <!-- a program with a Schedule (docs/calendar.md): the garden's clock at start (ISO 8601 with an
       offset, "" = now), read from the simulated FarmBot (sim, device, mqtt_*: as the action
       interface's) or, sim:=false, the wall clock -->
  <arg name="start_time" default="" />
  <arg name="sim" default="true" />
  <arg name="device" default="device_1" />
  <arg name="mqtt_host" default="127.0.0.1" />
  <arg name="mqtt_port" default="0" />
  <node name="app_controller" pkg="farmbot_rosplan" type="app_controller" output="screen" required="true">
    <param if="$(eval arg('app_path') != '')" name="app_path" value="$(arg app_path)" />
    <param if="$(eval arg('domain_path') != '')" name="domain_path" value="$(arg domain_path)" />
    <param name="problem_path" value="$(arg problem_path)" />
    <param name="transitions" value="$(arg transitions)" />
    <param name="planner" value="$(arg planner)" />
    <param name="fallback_planner" value="$(arg fallback_planner)" />
    <param if="$(eval arg('planner_time_limit') != '')" name="planner_time_limit" value="$(arg planner_time_limit)" />
    <param name="max_replans" value="$(arg max_replans)" />
    <param name="wait_for_applicable" value="$(arg wait_for_applicable)" />
    <param name="time_scale" value="$(arg time_scale)" type="str" />
    <param name="report_path" value="$(arg report_path)" />
    <param name="shutdown_on_finish" value="$(arg shutdown_on_finish)" />
    <param name="state_db" value="$(arg state_db)" />
    <param name="resume" value="$(arg resume)" />
    <param name="sync_param" value="$(arg sync_param)" />
    <param name="stop_grace" value="$(arg stop_grace)" />
    <param name="start_time" value="$(arg start_time)" type="str" />
    <param name="sim" value="$(arg sim)" />
    <param name="device" value="$(arg device)" />
    <param name="mqtt_host" value="$(arg mqtt_host)" />
    <param name="mqtt_port" value="$(arg mqtt_port)" />
  </node>
</launch>
