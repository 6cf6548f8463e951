cmake_minimum_required(VERSION 3.10)
project(quad_bringup)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-Wall -Wextra)

find_package(catkin REQUIRED COMPONENTS roscpp roslib rosbag std_srvs visualization_msgs tf2_msgs rosgraph_msgs nav_msgs sensor_msgs geometry_msgs quad_grasp_msgs quad_grasp_planner quad_se3_controller quad_sim_ode
  nodelet pluginlib)
find_package(Eigen3 REQUIRED)

# Exports QUAD_GRASP_SCENARIO_PATH and QUAD_GRASP_VEHICLE_FILE (this package's scenarios/ and
# config/vehicle.yaml) to whoever sources the workspace: the planner's CLI finds scenarios by name there.
catkin_add_env_hooks(50.quad_bringup SHELLS sh DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/env-hooks)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES quad_bringup_core
  CATKIN_DEPENDS roscpp quad_grasp_msgs quad_grasp_planner quad_se3_controller quad_sim_ode
  DEPENDS EIGEN3
)

# ---- ROS-free core: grasp metrics (the bag tools and the integration tests use them) and the Mission
add_library(quad_bringup_core src/grasp_metrics.cpp src/mission.cpp src/mission_flight.cpp src/replanner.cpp)
target_include_directories(quad_bringup_core PUBLIC include ${EIGEN3_INCLUDE_DIRS} ${catkin_INCLUDE_DIRS})
target_link_libraries(quad_bringup_core PUBLIC ${quad_grasp_planner_LIBRARIES} ${quad_se3_controller_LIBRARIES})

# ---- the mission's ROS side: its bag recorder (latched topics recorded as latched) and RViz markers
add_library(quad_bringup_ros src/bag_recorder.cpp src/rviz_markers.cpp src/mission_ros.cpp src/ros_conversions.cpp)
target_include_directories(quad_bringup_ros PUBLIC include ${catkin_INCLUDE_DIRS} ${EIGEN3_INCLUDE_DIRS})
target_link_libraries(quad_bringup_ros quad_bringup_core ${catkin_LIBRARIES})
add_dependencies(quad_bringup_ros ${catkin_EXPORTED_TARGETS})

# The mission's body once, run as a process (mission) or as a nodelet (nodelet_plugins.xml)
add_library(quad_bringup_mission_node src/nodes/mission.cpp)
target_include_directories(quad_bringup_mission_node PUBLIC include ${catkin_INCLUDE_DIRS})
target_link_libraries(quad_bringup_mission_node PUBLIC quad_bringup_ros ${catkin_LIBRARIES})
add_dependencies(quad_bringup_mission_node ${catkin_EXPORTED_TARGETS})
add_library(quad_bringup_nodelets src/nodes/nodelets.cpp)
target_link_libraries(quad_bringup_nodelets quad_bringup_mission_node)
quad_grasp_add_node(mission NAME mission BODY quad_bringup::runMission LIBRARIES quad_bringup_mission_node)

# ---- the whole pipeline in one process, without a master (in_process.h): the cores, the nodes' message
# conversions and parameter loaders; fly_in_process and campaign --in-process
add_library(quad_bringup_in_process src/in_process.cpp)
target_include_directories(quad_bringup_in_process PUBLIC include ${catkin_INCLUDE_DIRS} ${EIGEN3_INCLUDE_DIRS})
target_link_libraries(quad_bringup_in_process quad_bringup_ros ${quad_sim_ode_LIBRARIES} ${catkin_LIBRARIES})
add_dependencies(quad_bringup_in_process ${catkin_EXPORTED_TARGETS})
add_executable(fly_in_process src/nodes/fly_in_process.cpp)
target_link_libraries(fly_in_process quad_bringup_in_process)

catkin_install_python(PROGRAMS scripts/inspect_grasp scripts/rviz_snapshot scripts/repeat_seed scripts/campaign DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

install(DIRECTORY config launch scenarios DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})

if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  # The shipped vehicle and scenario files load through the planner's io library, and every scenario plans.
  catkin_add_gtest(test_shipped_files test/test_shipped_files.cpp)
  target_include_directories(test_shipped_files PRIVATE ${catkin_INCLUDE_DIRS})
  target_link_libraries(test_shipped_files ${catkin_LIBRARIES} gtest_main)
  target_compile_definitions(test_shipped_files PRIVATE QUAD_BRINGUP_DIR="${CMAKE_CURRENT_SOURCE_DIR}"
    PLAN_GRASP_CLI="${CATKIN_DEVEL_PREFIX}/lib/quad_grasp_planner/plan_grasp")
  catkin_add_gtest(test_mission test/test_mission.cpp)
  target_link_libraries(test_mission quad_bringup_core gtest_main)
  catkin_add_gtest(test_replanner test/test_replanner.cpp)
  target_link_libraries(test_replanner quad_bringup_core gtest_main)
  catkin_add_gtest(test_bringup_core test/test_grasp_metrics.cpp)
  target_link_libraries(test_bringup_core quad_bringup_core gtest_main)
  catkin_add_gtest(test_bag_recorder test/test_bag_recorder.cpp)
  target_link_libraries(test_bag_recorder quad_bringup_ros gtest)
  catkin_add_gtest(test_closed_loop test/test_closed_loop.cpp)
  target_include_directories(test_closed_loop PRIVATE ${catkin_INCLUDE_DIRS})
  target_link_libraries(test_closed_loop ${quad_grasp_planner_LIBRARIES} ${quad_se3_controller_LIBRARIES}
    ${quad_sim_ode_LIBRARIES} gtest_main)

  # The README's split across three hosts, in network namespaces (root only; skipped elsewhere).
  catkin_add_gtest(test_repeat_seed test/test_repeat_seed.cpp)
  target_link_libraries(test_repeat_seed gtest_main)
  add_dependencies(test_repeat_seed mission)
  catkin_add_gtest(test_campaign test/test_campaign.cpp)
  target_link_libraries(test_campaign gtest_main)
  add_dependencies(test_campaign mission fly_in_process)
  catkin_add_gtest(test_split_hosts test/test_split_hosts.cpp)
  target_link_libraries(test_split_hosts gtest_main)
  target_compile_definitions(test_split_hosts PRIVATE
    SPLIT_HOSTS_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/scripts/split_hosts_demo")

  # rostests: the whole suite, headless, with real nodes and a real master
  add_rostest_gtest(test_plan_grasp_service test/plan_grasp_service.test test/test_plan_grasp_service.cpp)
  target_include_directories(test_plan_grasp_service PRIVATE ${catkin_INCLUDE_DIRS})
  target_link_libraries(test_plan_grasp_service ${catkin_LIBRARIES})
  add_dependencies(test_plan_grasp_service ${catkin_EXPORTED_TARGETS})
  add_rostest_gtest(test_onboard_failsafe test/onboard_failsafe.test test/test_onboard_failsafe.cpp)
  target_include_directories(test_onboard_failsafe PRIVATE ${catkin_INCLUDE_DIRS} ${EIGEN3_INCLUDE_DIRS})
  target_link_libraries(test_onboard_failsafe ${catkin_LIBRARIES})
  add_dependencies(test_onboard_failsafe ${catkin_EXPORTED_TARGETS})
  add_rostest_gtest(test_failsafe_landing test/failsafe_landing.test test/test_failsafe_landing.cpp)
  add_rostest(test/failsafe_landing_closure.test DEPENDENCIES test_failsafe_landing)
  target_include_directories(test_failsafe_landing PRIVATE ${catkin_INCLUDE_DIRS} ${EIGEN3_INCLUDE_DIRS})
  target_link_libraries(test_failsafe_landing ${catkin_LIBRARIES})
  add_dependencies(test_failsafe_landing ${catkin_EXPORTED_TARGETS})
  add_rostest_gtest(test_grasp_pipeline test/pipeline_thesis_7_1_fixed_target.test test/test_grasp_pipeline.cpp)
  target_include_directories(test_grasp_pipeline PRIVATE ${catkin_INCLUDE_DIRS})
  target_link_libraries(test_grasp_pipeline ${catkin_LIBRARIES})
  add_dependencies(test_grasp_pipeline ${catkin_EXPORTED_TARGETS})
  add_rostest(test/pipeline_thesis_7_2_moving_target.test DEPENDENCIES test_grasp_pipeline)
  add_rostest(test/pipeline_thesis_7_4_moving_target.test DEPENDENCIES test_grasp_pipeline)
  add_rostest(test/pipeline_pick_and_place.test DEPENDENCIES test_grasp_pipeline)
  # The fastest transfers that fly within the bounds (10 + 5 points), shorter than the launch files' flags.
  add_rostest(test/pipeline_fast_transfers_default.test DEPENDENCIES test_grasp_pipeline)
  add_rostest(test/pipeline_fast_transfers_thesis_7_1_fixed_target.test DEPENDENCIES test_grasp_pipeline)
  add_rostest(test/pipeline_frontier_pick_and_place.test DEPENDENCIES test_grasp_pipeline)
  # A target that moves on its own and changes its motion: missed without re-planning, held with it. Every
  # pipeline rostest flies in lockstep (#15): the simulator waits for each node, and for the mission while it
  # re-plans, so the verdicts do not depend on the machine's load.
  add_rostest_gtest(test_moving_target_pipeline test/pipeline_moving_target_speeds_up_no_replan.test
    test/test_moving_target_pipeline.cpp)
  target_include_directories(test_moving_target_pipeline PRIVATE ${catkin_INCLUDE_DIRS} ${EIGEN3_INCLUDE_DIRS})
  target_link_libraries(test_moving_target_pipeline ${catkin_LIBRARIES})
  add_dependencies(test_moving_target_pipeline ${catkin_EXPORTED_TARGETS})
  foreach(t moving_target_turns_no_replan moving_target_speeds_up moving_target_turns moving_target_pick_and_place)
    add_rostest(test/pipeline_${t}.test DEPENDENCIES test_moving_target_pipeline)
  endforeach()
  # Every shipped YAML through the parameter struct of each node that loads it, on a real master.
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(YAML_CPP REQUIRED yaml-cpp)
  add_rostest_gtest(test_shipped_params test/shipped_params.test test/test_shipped_params.cpp)
  target_include_directories(test_shipped_params PRIVATE ${catkin_INCLUDE_DIRS} ${EIGEN3_INCLUDE_DIRS}
    ${YAML_CPP_INCLUDE_DIRS})
  target_link_libraries(test_shipped_params quad_bringup_ros ${quad_sim_ode_LIBRARIES} ${catkin_LIBRARIES}
    ${YAML_CPP_LIBRARIES})
  add_dependencies(test_shipped_params ${catkin_EXPORTED_TARGETS})
  add_rostest_gtest(test_sim_hover test/sim_hover.test test/test_sim_hover.cpp)
  target_include_directories(test_sim_hover PRIVATE ${catkin_INCLUDE_DIRS})
  target_link_libraries(test_sim_hover ${catkin_LIBRARIES})
  add_dependencies(test_sim_hover ${catkin_EXPORTED_TARGETS})
endif()
