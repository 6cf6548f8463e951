# Of this package's libraries, what the vehicle side (the controller, the simulator's nodes) links: no
# planner, no NLopt.
#   quad_grasp_planner_MODEL_LIBRARIES      the vehicle model and flat map (ROS-free)
#   quad_grasp_planner_MODEL_ROS_LIBRARIES  those, their ROS conversions and the parameter helpers
set(quad_grasp_planner_MODEL_LIBRARIES "")
set(quad_grasp_planner_MODEL_ROS_LIBRARIES "")
foreach(_qgp_lib ${quad_grasp_planner_LIBRARIES})
  if(_qgp_lib MATCHES "quad_grasp_planner_model(\\.so)?$")
    list(APPEND quad_grasp_planner_MODEL_LIBRARIES ${_qgp_lib})
    list(APPEND quad_grasp_planner_MODEL_ROS_LIBRARIES ${_qgp_lib})
  elseif(_qgp_lib MATCHES "quad_grasp_planner_model_ros(\\.so)?$")
    list(APPEND quad_grasp_planner_MODEL_ROS_LIBRARIES ${_qgp_lib})
  endif()
endforeach()
