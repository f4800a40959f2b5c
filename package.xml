<?xml version="1.0"?>
<package format="3">
  <name>farmbot_rosplan</name>
  <version>0.1.0</version>
  <description>
    Classical AI planning for the FarmBot: PDDL domains, a ROSPlan-compatible
    planning system in rospy, real planners (Fast Downward/LAMA, FF, BFWS,
    Dual-BFWS) checked by VAL, a FarmBot MQTT/CeleryScript action interface,
    a simulated FarmBot, and an Agent Planning Program controller.
  </description>
  <maintainer email="dev@farmbot-rosplan.local">farmbot_rosplan developers</maintainer>
  <license>MIT</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <exec_depend>message_runtime</exec_depend>
  <depend>std_msgs</depend>
  <depend>std_srvs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>actionlib_msgs</depend>
  <exec_depend>rospy</exec_depend>
  <exec_depend>actionlib</exec_depend>
  <exec_depend>roslaunch</exec_depend>
  <exec_depend>mosquitto</exec_depend>
  <test_depend>rostest</test_depend>
</package>
