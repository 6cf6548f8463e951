<?xml version="1.0"?>
<package format="2">
  <name>quad_bringup</name>
  <version>0.1.0</version>
  <description>Launch files, configuration, scenarios, integration tests and bag tools of the quad_grasp suite.</description>
  <maintainer email="dev@quad-grasp.invalid">quad_grasp developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <depend>roscpp</depend>
  <depend>nodelet</depend>
  <depend>pluginlib</depend>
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
  <!-- inspect_grasp and rviz_snapshot -->
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-yaml</exec_depend>
  <exec_depend>python3-pil</exec_depend>
  <!-- machine:= launches over ssh -->
  <exec_depend>python3-paramiko</exec_depend>
  <!-- rviz:=true, rviz_snapshot and its test (optional: installed by catkin_ws_setup.sh with-rviz; the test
       skips without them); split_hosts_demo needs iproute2 and root -->
  <exec_depend>rviz</exec_depend>
  <test_depend>xvfb</test_depend>
  <test_depend>iproute2</test_depend>
  <test_depend>gtest</test_depend>
  <test_depend>yaml-cpp</test_depend>
  <test_depend>rostest</test_depend>
  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>
