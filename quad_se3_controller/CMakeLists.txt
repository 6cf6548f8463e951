cmake_minimum_required(VERSION 3.10)
project(quad_se3_controller)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-Wall -Wextra)

find_package(catkin REQUIRED COMPONENTS roscpp quad_grasp_msgs quad_grasp_planner)
find_package(Eigen3 REQUIRED)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES quad_se3_controller_core
  CATKIN_DEPENDS roscpp quad_grasp_msgs quad_grasp_planner
  DEPENDS EIGEN3
)

# ---- ROS-free core (reuses the planner's geometry and flat map)
add_library(quad_se3_controller_core src/se3_controller.cpp)
target_include_directories(quad_se3_controller_core PUBLIC include ${EIGEN3_INCLUDE_DIRS} ${quad_grasp_planner_INCLUDE_DIRS})
target_link_libraries(quad_se3_controller_core ${quad_grasp_planner_LIBRARIES})

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_controller_core test/test_se3_controller.cpp)
  target_link_libraries(test_controller_core quad_se3_controller_core gtest_main)
endif()
