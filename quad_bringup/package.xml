<?xml version="1.0"?>
<package format="2">
  <name>quad_bringup</name>
  <version>0.1.0</version>
  <description>Launch files, configuration, scenarios, integration tests and bag tools of the quad_grasp suite.</description>
  <maintainer email="dev@quad-grasp.invalid">quad_grasp developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <depend>roscpp</depend>
  <depend>quad_grasp_msgs</depend>
  <depend>quad_grasp_planner</depend>
  <depend>quad_se3_controller</depend>
  <depend>quad_sim_ode</depend>
  <depend>rosbag</depend>
  <depend>visualization_msgs</depend>
  <depend>roslib</depend>
  <depend>std_srvs</depend>
  <depend>tf2_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>rosgraph_msgs</depend>
  <depend>eigen</depend>
  <exec_depend>roslaunch</exec_depend>
  <test_depend>gtest</test_depend>
  <test_depend>rostest</test_depend>
</package>
