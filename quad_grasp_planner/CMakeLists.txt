cmake_minimum_required(VERSION 3.10)
project(quad_grasp_planner)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-Wall -Wextra)

find_package(catkin REQUIRED COMPONENTS roscpp rosgraph_msgs quad_grasp_msgs)
find_package(Eigen3 REQUIRED)
find_package(Boost REQUIRED)
find_package(NLopt CONFIG REQUIRED)
if(TARGET NLopt::nlopt_cxx)
  set(NLOPT_TARGET NLopt::nlopt_cxx)
else()
  set(NLOPT_TARGET NLopt::nlopt)
endif()

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES quad_grasp_planner_model quad_grasp_planner_model_ros quad_grasp_planner_core quad_grasp_planner_io
    quad_grasp_planner_ros
  CATKIN_DEPENDS roscpp rosgraph_msgs quad_grasp_msgs
  DEPENDS EIGEN3 Boost
  CFG_EXTRAS quad_grasp_planner-extras.cmake quad_grasp_nodes.cmake  # quad_grasp_planner_MODEL(_ROS)_LIBRARIES; quad_grasp_add_node
)

# ---- ROS-free vehicle model and flat map (Eigen only): what the controller needs of the planner
add_library(quad_grasp_planner_model src/vehicle_params.cpp src/flat_map.cpp)
target_include_directories(quad_grasp_planner_model PUBLIC include ${EIGEN3_INCLUDE_DIRS})

# ---- ROS-free planner core: B-splines, transfers, closures, the min-time search (NLopt)
add_library(quad_grasp_planner_core
  src/bspline.cpp
  src/transfer.cpp
  src/closure.cpp
  src/transfer_violation.cpp
  src/min_time_transfer.cpp
  src/shape_optimisation.cpp
  src/sqp.cpp
  src/plan_validation.cpp
  src/grasp_planner.cpp
)
target_include_directories(quad_grasp_planner_core PUBLIC include ${EIGEN3_INCLUDE_DIRS} ${Boost_INCLUDE_DIRS})
target_link_libraries(quad_grasp_planner_core PUBLIC quad_grasp_planner_model ${NLOPT_TARGET})

# ---- scenario / vehicle YAML and trajectory export (ROS-free, yaml-cpp)
find_package(PkgConfig REQUIRED)
pkg_check_modules(YAML_CPP REQUIRED yaml-cpp)
add_library(quad_grasp_planner_io src/scenario_io.cpp)
target_include_directories(quad_grasp_planner_io PUBLIC include ${YAML_CPP_INCLUDE_DIRS})
target_link_libraries(quad_grasp_planner_io PUBLIC quad_grasp_planner_core ${YAML_CPP_LIBRARIES})

# ---- ROS layer: conversions (those of the vehicle model alone in a library of their own), the service
# node and the CLI
add_library(quad_grasp_planner_model_ros src/nodes/model_conversions.cpp src/nodes/param_loading.cpp src/nodes/param_source.cpp
  src/nodes/lockstep_client.cpp src/nodes/node_context.cpp)
target_include_directories(quad_grasp_planner_model_ros PUBLIC include ${catkin_INCLUDE_DIRS})
target_link_libraries(quad_grasp_planner_model_ros PUBLIC quad_grasp_planner_model ${catkin_LIBRARIES} ${YAML_CPP_LIBRARIES})
add_dependencies(quad_grasp_planner_model_ros ${catkin_EXPORTED_TARGETS})
add_library(quad_grasp_planner_ros src/nodes/ros_conversions.cpp)
target_include_directories(quad_grasp_planner_ros PUBLIC include ${catkin_INCLUDE_DIRS})
target_link_libraries(quad_grasp_planner_ros PUBLIC quad_grasp_planner_model_ros quad_grasp_planner_core ${catkin_LIBRARIES})
add_dependencies(quad_grasp_planner_ros ${catkin_EXPORTED_TARGETS})

add_executable(plan_grasp_server src/nodes/plan_grasp_server.cpp)
target_link_libraries(plan_grasp_server quad_grasp_planner_ros)

add_executable(plan_grasp src/nodes/plan_grasp_cli.cpp)
target_include_directories(plan_grasp PRIVATE ${catkin_INCLUDE_DIRS})
target_link_libraries(plan_grasp quad_grasp_planner_io ${catkin_LIBRARIES})

# ---- benchmarks (plain executables: rosrun quad_grasp_planner planner_benchmark | optimality_benchmark)
add_library(quad_grasp_planner_benchmark_scenarios STATIC benchmark/benchmark_scenarios.cpp)
target_link_libraries(quad_grasp_planner_benchmark_scenarios PUBLIC quad_grasp_planner_core)
add_executable(planner_benchmark benchmark/planner_benchmark.cpp)
target_link_libraries(planner_benchmark quad_grasp_planner_benchmark_scenarios)
add_executable(meeting_benchmark benchmark/meeting_benchmark.cpp)
target_link_libraries(meeting_benchmark quad_grasp_planner_benchmark_scenarios)

# The optimality reference: the vehicle's true minimum time by multiple shooting with IPOPT
# (coinor-libipopt-dev). A benchmark-only dependency: no library or node of the suite links it.
pkg_check_modules(IPOPT IMPORTED_TARGET ipopt)
if(IPOPT_FOUND)
  add_library(quad_grasp_planner_optimality STATIC benchmark/min_time_ocp.cpp)
  target_include_directories(quad_grasp_planner_optimality PUBLIC benchmark)
  target_link_libraries(quad_grasp_planner_optimality PUBLIC quad_grasp_planner_core PkgConfig::IPOPT)
  add_executable(optimality_benchmark benchmark/optimality_benchmark.cpp)
  target_link_libraries(optimality_benchmark quad_grasp_planner_optimality quad_grasp_planner_benchmark_scenarios)
  add_executable(spline_space_benchmark benchmark/spline_space_benchmark.cpp)
  target_include_directories(spline_space_benchmark PRIVATE src)  # the shape optimisation's constraints
  target_link_libraries(spline_space_benchmark quad_grasp_planner_optimality quad_grasp_planner_benchmark_scenarios PkgConfig::IPOPT)
  set(OPTIMALITY_TARGETS optimality_benchmark spline_space_benchmark)
else()
  message(WARNING "IPOPT (coinor-libipopt-dev) not found: optimality_benchmark and test_optimality are not built")
endif()

install(TARGETS quad_grasp_planner_model quad_grasp_planner_model_ros quad_grasp_planner_core quad_grasp_planner_io
  quad_grasp_planner_ros
  plan_grasp_server plan_grasp planner_benchmark meeting_benchmark ${OPTIMALITY_TARGETS}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION}
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(DIRECTORY include/${PROJECT_NAME}/ DESTINATION ${CATKIN_PACKAGE_INCLUDE_DESTINATION})

# ---- tests
if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_planner_core
    test/test_vehicle_params.cpp
    test/test_flat_map.cpp
    test/test_bspline.cpp
    test/test_closure.cpp
    test/test_min_time_transfer.cpp
    test/test_grasp_planner.cpp
    test/test_shape_optimisation.cpp
    test/test_c4_transfers.cpp
    test/test_sqp.cpp
  )
  target_link_libraries(test_planner_core quad_grasp_planner_io gtest_main)
  target_include_directories(test_planner_core PRIVATE src)  # the core's private headers
  # The parameter readers over a launch's dump, without a master (the ROS layer's libraries, not the core),
  # and plan_grasp_server's options read through them.
  catkin_add_gtest(test_param_source test/test_param_source.cpp)
  target_link_libraries(test_param_source quad_grasp_planner_ros gtest_main)  # (and so the model's ROS layer)
  if(IPOPT_FOUND)
    catkin_add_gtest(test_optimality test/test_optimality.cpp)
    target_link_libraries(test_optimality quad_grasp_planner_optimality quad_grasp_planner_core gtest_main)
    target_include_directories(test_optimality PRIVATE src)  # the shape optimisation's constraints
  endif()
endif()
