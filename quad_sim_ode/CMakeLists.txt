cmake_minimum_required(VERSION 3.10)
project(quad_sim_ode)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
add_compile_options(-Wall -Wextra)

find_package(catkin REQUIRED COMPONENTS roscpp quad_grasp_msgs)
find_package(Eigen3 REQUIRED)
find_package(Boost REQUIRED)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES quad_sim_ode_core
  CATKIN_DEPENDS roscpp quad_grasp_msgs
  DEPENDS EIGEN3 Boost
)

# ---- ROS-free core: Newton-Euler dynamics integrated with boost::numeric::odeint
add_library(quad_sim_ode_core src/rigid_body.cpp)
target_include_directories(quad_sim_ode_core PUBLIC include ${EIGEN3_INCLUDE_DIRS} ${Boost_INCLUDE_DIRS})

if(CATKIN_ENABLE_TESTING)
  catkin_add_gtest(test_sim_core test/test_rigid_body.cpp)
  target_link_libraries(test_sim_core quad_sim_ode_core gtest_main)
endif()
