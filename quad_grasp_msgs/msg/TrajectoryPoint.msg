# One sample of a planned trajectory: flat outputs, the state and inputs the flat map gives for them.
# World frame W (z up) unless marked body (B = quad/base_link).
# position and velocity are the body origin O_B's. acceleration, jerk and snap are those of the flat output
# the phase is planned in, whose flat map the orientation, rates, thrust and torque are: O_B's, except on a
# transfer flown holding a payload, planned for the loaded vehicle's centre of mass r_B + R_W_B c (c from
# O_B to it, body frame), so that thrust and attitude are exactly what the loaded vehicle needs.
uint8 PHASE_APPROACH=0   # transfer from the initial state to the closure
uint8 PHASE_GRASP=1      # gripper-closure trajectory: gripper centre on the target
uint8 PHASE_DEPART=2     # transfer from the closure to the final state

duration time_from_start
geometry_msgs/Point position          # r_B [m]
geometry_msgs/Vector3 velocity        # [m/s]
geometry_msgs/Vector3 acceleration    # [m/s^2]
geometry_msgs/Vector3 jerk            # [m/s^3]
geometry_msgs/Vector3 snap            # [m/s^4]
float64 yaw                           # [rad], unwrapped
float64 yaw_rate                      # [rad/s]
float64 yaw_acceleration              # [rad/s^2]
geometry_msgs/Quaternion orientation  # q_W_B
geometry_msgs/Vector3 angular_velocity      # omega_B, body frame [rad/s]
geometry_msgs/Vector3 angular_acceleration  # omega_dot_B, body frame [rad/s^2]
float64 thrust                        # u1, along body z [N]
geometry_msgs/Vector3 torque          # (u2, u3, u4), body frame [N m]
float64[4] rotor_forces               # F1..F4 [N]; rotor 1 at +x, 2 at +y, 3 at -x, 4 at -y
geometry_msgs/Point gripper_position  # r_G = r_B + R_W_B r_G_B [m]
geometry_msgs/Point target_position   # r_T [m]
uint8 phase                           # PHASE_*
