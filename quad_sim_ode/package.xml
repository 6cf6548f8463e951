<?xml version="1.0"?>
<package format="2">
  <name>quad_sim_ode</name>
  <version>0.1.0</version>
  <description>Quadrotor, gripper and moving-target simulator: rigid-body ODE (boost odeint), motors, mocap, IMU, radio link.</description>
  <maintainer email="dev@quad-grasp.invalid">quad_grasp developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <depend>roscpp</depend>
  <depend>nodelet</depend>
  <depend>pluginlib</depend>
  <depend>quad_grasp_msgs</depend>
  <depend>quad_grasp_planner</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>rosgraph_msgs</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_msgs</depend>
  <depend>std_srvs</depend>
  <depend>eigen</depend>
  <depend>boost</depend>
  <test_depend>gtest</test_depend>
  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>
