cmake_minimum_required(VERSION 3.10)
project(quad_grasp_msgs)

find_package(catkin REQUIRED COMPONENTS message_generation std_msgs geometry_msgs)

add_message_files(FILES
  FlatState.msg
  ClosureParameters.msg
  TrajectoryPoint.msg
  GraspTrajectory.msg
  AttitudeCommand.msg
  RotorCommand.msg
  GripperCommand.msg
  GripperState.msg
  TrackingReference.msg
  OnboardStatus.msg
  MissionResult.msg
  LockstepAck.msg
)
add_service_files(FILES PlanGrasp.srv SetTarget.srv)
generate_messages(DEPENDENCIES std_msgs geometry_msgs)

catkin_package(CATKIN_DEPENDS message_runtime std_msgs geometry_msgs)
