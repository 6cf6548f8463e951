cmake_minimum_required(VERSION 3.10)
project(quad_sim_ode)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-Wall -Wextra)

find_package(catkin REQUIRED COMPONENTS roscpp quad_grasp_msgs geometry_msgs nav_msgs sensor_msgs rosgraph_msgs tf2_ros tf2_msgs std_srvs
  nodelet pluginlib)
find_package(quad_grasp_planner REQUIRED)
find_package(Eigen3 REQUIRED)
find_package(Boost REQUIRED)
# Of the planner's libraries the simulator's nodes link the vehicle model's ROS conversions
# (vehicle.yaml is read by one loader) and the parameter helpers: no planner, no NLopt.
if(NOT quad_grasp_planner_MODEL_LIBRARIES OR NOT quad_grasp_planner_MODEL_ROS_LIBRARIES)
  message(FATAL_ERROR "quad_grasp_planner exports no model libraries: ${quad_grasp_planner_LIBRARIES}")
endif()

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES quad_sim_ode_core quad_sim_ode_ros
  CATKIN_DEPENDS roscpp quad_grasp_msgs quad_grasp_planner geometry_msgs nav_msgs sensor_msgs rosgraph_msgs tf2_ros tf2_msgs
    std_srvs nodelet pluginlib
  DEPENDS EIGEN3 Boost
)

# ---- ROS-free core: Newton-Euler dynamics integrated with boost::numeric::odeint
add_library(quad_sim_ode_core src/quadrotor_sim.cpp src/sensors.cpp src/target_motion.cpp src/sim_world.cpp src/sim_runner.cpp
  src/lockstep_barrier.cpp)
target_include_directories(quad_sim_ode_core PUBLIC include ${EIGEN3_INCLUDE_DIRS} ${Boost_INCLUDE_DIRS})

# ---- nodes
add_library(quad_sim_ode_ros src/nodes/ros_conversions.cpp src/nodes/sim_topics.cpp src/nodes/sim_lockstep_link.cpp)
target_include_directories(quad_sim_ode_ros PUBLIC include ${catkin_INCLUDE_DIRS} ${quad_grasp_planner_INCLUDE_DIRS})
target_link_libraries(quad_sim_ode_ros PUBLIC quad_sim_ode_core ${quad_grasp_planner_MODEL_ROS_LIBRARIES}
  ${catkin_LIBRARIES})
add_dependencies(quad_sim_ode_ros ${catkin_EXPORTED_TARGETS})
# Each node's body once, run as a process (quad_sim, radio_link) or as a nodelet (nodelet_plugins.xml)
add_library(quad_sim_ode_nodes src/nodes/sim_node.cpp src/nodes/radio_link_node.cpp)
target_link_libraries(quad_sim_ode_nodes PUBLIC quad_sim_ode_ros)
add_library(quad_sim_ode_nodelets src/nodes/nodelets.cpp)
target_link_libraries(quad_sim_ode_nodelets quad_sim_ode_nodes)
quad_grasp_add_node(sim_node NAME quad_sim BODY quad_sim_ode::runSim OWN_CLOCK LIBRARIES quad_sim_ode_nodes)
quad_grasp_add_node(radio_link_node NAME radio_link BODY quad_sim_ode::runRadioLink LIBRARIES quad_sim_ode_nodes)
add_executable(hover_responder src/nodes/hover_responder.cpp)
target_link_libraries(hover_responder quad_sim_ode_ros)
set_target_properties(sim_node PROPERTIES OUTPUT_NAME quad_sim)
add_executable(sim_benchmark src/nodes/sim_benchmark.cpp)
target_link_libraries(sim_benchmark quad_sim_ode_core)
set_target_properties(radio_link_node PROPERTIES OUTPUT_NAME radio_link)

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_sim_core test/test_sim_core.cpp)
  target_link_libraries(test_sim_core quad_sim_ode_core gtest_main)
  catkin_add_gtest(test_sim_runner test/test_sim_runner.cpp)
  target_link_libraries(test_sim_runner quad_sim_ode_core gtest_main)
  catkin_add_gtest(test_lockstep_barrier test/test_lockstep_barrier.cpp)
  target_link_libraries(test_lockstep_barrier quad_sim_ode_core gtest_main)
endif()
