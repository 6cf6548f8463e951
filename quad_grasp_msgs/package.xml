<?xml version="1.0"?>
<package format="2">
  <name>quad_grasp_msgs</name>
  <version>0.1.0</version>
  <description>Messages and the plan_grasp service of the quad_grasp suite.</description>
  <maintainer email="dev@quad-grasp.invalid">quad_grasp developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <build_depend>message_generation</build_depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <exec_depend>message_runtime</exec_depend>
</package>
