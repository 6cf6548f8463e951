cmake_minimum_required(VERSION 3.10)
project(quad_se3_controller)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-Wall -Wextra)

find_package(catkin REQUIRED COMPONENTS roscpp geometry_msgs sensor_msgs nav_msgs quad_grasp_msgs nodelet pluginlib)
find_package(quad_grasp_planner REQUIRED)
find_package(Eigen3 REQUIRED)
# Of the planner's libraries the controller links the vehicle model and flat map, and their ROS
# conversions: no planner and no NLopt on the vehicle (test_onboard_links checks the binary with ldd).
if(NOT quad_grasp_planner_MODEL_LIBRARIES OR NOT quad_grasp_planner_MODEL_ROS_LIBRARIES)
  message(FATAL_ERROR "quad_grasp_planner exports no model libraries: ${quad_grasp_planner_LIBRARIES}")
endif()

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES quad_se3_controller_core quad_se3_controller_ros
  CATKIN_DEPENDS roscpp geometry_msgs sensor_msgs nav_msgs quad_grasp_msgs quad_grasp_planner nodelet pluginlib
  DEPENDS EIGEN3
)

# ---- ROS-free core (reuses the planner's geometry and flat map)
add_library(quad_se3_controller_core src/se3_controller.cpp src/onboard_controller.cpp src/reference_trajectory.cpp
  src/base_station.cpp src/target_estimator.cpp)
target_include_directories(quad_se3_controller_core PUBLIC include ${EIGEN3_INCLUDE_DIRS} ${quad_grasp_planner_INCLUDE_DIRS})
target_link_libraries(quad_se3_controller_core PUBLIC ${quad_grasp_planner_MODEL_LIBRARIES})

# ---- nodes
add_library(quad_se3_controller_ros src/nodes/ros_conversions.cpp)
target_include_directories(quad_se3_controller_ros PUBLIC include ${catkin_INCLUDE_DIRS})
target_link_libraries(quad_se3_controller_ros PUBLIC quad_se3_controller_core ${quad_grasp_planner_MODEL_ROS_LIBRARIES} ${catkin_LIBRARIES})
add_dependencies(quad_se3_controller_ros ${catkin_EXPORTED_TARGETS})
# Each node's body once, run as a process or as a nodelet (nodelet_plugins.xml). The onboard loop's body has
# a library of its own: the vehicle's binary links no more than it needs (test_onboard_links).
add_library(quad_se3_controller_onboard_node src/nodes/onboard_attitude.cpp)
target_link_libraries(quad_se3_controller_onboard_node PUBLIC quad_se3_controller_ros)
add_library(quad_se3_controller_nodes src/nodes/base_station.cpp src/nodes/target_tracker.cpp)
target_link_libraries(quad_se3_controller_nodes PUBLIC quad_se3_controller_ros)
add_library(quad_se3_controller_nodelets src/nodes/nodelets.cpp)
target_link_libraries(quad_se3_controller_nodelets quad_se3_controller_onboard_node quad_se3_controller_nodes)
quad_grasp_add_node(onboard_attitude NAME onboard_attitude BODY quad_se3_controller::runOnboardAttitude
  LIBRARIES quad_se3_controller_onboard_node)
quad_grasp_add_node(base_station NAME base_station BODY quad_se3_controller::runBaseStation LIBRARIES quad_se3_controller_nodes)
quad_grasp_add_node(target_tracker NAME target_tracker BODY quad_se3_controller::runTargetTracker
  LIBRARIES quad_se3_controller_nodes)

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_controller_core test/test_se3_controller.cpp)
  target_link_libraries(test_controller_core quad_se3_controller_core gtest_main)
  catkin_add_gtest(test_target_estimator test/test_target_estimator.cpp)
  target_link_libraries(test_target_estimator quad_se3_controller_core gtest_main)
  catkin_add_gtest(test_base_station test/test_base_station.cpp)
  target_link_libraries(test_base_station quad_se3_controller_core gtest_main)
  # The vehicle side carries no planner: neither node links NLopt.
  catkin_add_gtest(test_onboard_links test/test_onboard_links.cpp)
  target_link_libraries(test_onboard_links gtest_main)
  target_compile_definitions(test_onboard_links PRIVATE ONBOARD_BINARY="$<TARGET_FILE:onboard_attitude>"
    BASE_STATION_BINARY="$<TARGET_FILE:base_station>")
  add_dependencies(test_onboard_links onboard_attitude base_station)
endif()
