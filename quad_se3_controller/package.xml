<?xml version="1.0"?>
<package format="2">
  <name>quad_se3_controller</name>
  <version>0.1.0</version>
  <description>Geometric SE(3) tracking controller split into a base-station node and an onboard attitude loop.</description>
  <maintainer email="dev@quad-grasp.invalid">quad_grasp developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <depend>roscpp</depend>
  <depend>nodelet</depend>
  <depend>pluginlib</depend>
  <depend>geometry_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>quad_grasp_msgs</depend>
  <depend>quad_grasp_planner</depend>
  <depend>eigen</depend>
  <test_depend>gtest</test_depend>
  <export>
    <nodelet plugin="${prefix}/nodelet_plugins.xml"/>
  </export>
</package>
