# The reference the base station tracks at header.stamp, and how well it does (published at its rate).
Header header                       # stamp: sim time the reference is for; frame_id world
TrajectoryPoint point               # the reference (time_from_start: along the active trajectory)
bool active                         # false: holding a point (before a trajectory, or after its end)
geometry_msgs/Vector3 position_error  # e_p = r_ref - r_measured, world [m]
geometry_msgs/Vector3 velocity_error  # e_v, world [m/s]
geometry_msgs/Vector3 attitude_error  # e_R, body [rad-ish: |e_R| = sin(angle)]
geometry_msgs/Vector3 target_correction  # the target feedback's shift, included in point.position (target_feedback_lead) [m]
