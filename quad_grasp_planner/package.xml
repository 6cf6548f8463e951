<?xml version="1.0"?>
<package format="2">
  <name>quad_grasp_planner</name>
  <version>0.1.0</version>
  <description>
    Time-optimal aerial grasp planner (Spica 2012): differential flatness, gripper-closure
    trajectories, B-spline transfers, minimum-time optimisation, and the plan_grasp service.
  </description>
  <maintainer email="dev@quad-grasp.invalid">quad_grasp developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>
  <depend>roscpp</depend>
  <depend>rosgraph_msgs</depend>
  <depend>yaml-cpp</depend>
  <depend>quad_grasp_msgs</depend>
  <depend>eigen</depend>
  <depend>boost</depend>
  <depend>nlopt</depend>
  <!-- the optimality benchmark's reference solver only (optimality_benchmark, test_optimality) -->
  <build_depend>coinor-libipopt-dev</build_depend>
  <test_depend>coinor-libipopt-dev</test_depend>
  <test_depend>gtest</test_depend>
</package>
