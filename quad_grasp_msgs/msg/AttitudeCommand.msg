# Base station -> (radio link) -> onboard attitude loop (thesis ch. 9). Body frame B = quad/base_link.
Header header                          # stamp: time of the motion-capture pose it was computed from
uint32 sequence                        # increments per command: lets the onboard side count drops
float64 thrust                         # u1 [N]
float64 thrust_rate                    # du1/dt of the reference [N/s]: the onboard loop carries the thrust forward with it
                                       # between packets (held, it lags a fast maneuver's thrust by half a packet period)
geometry_msgs/Quaternion orientation   # desired attitude q_W_Bd
geometry_msgs/Vector3 attitude_torque  # K_R e_R, body frame [N m] (sign: the torque to apply), with the base station's K_R
geometry_msgs/Vector3 angular_velocity      # omega_ref rotated into the current body frame [rad/s]
geometry_msgs/Vector3 angular_acceleration  # omega_dot_ref, roll and pitch rotated into the current body frame, yaw the reference's own [rad/s^2]
geometry_msgs/Vector3 angular_jerk          # the reference's rate of change of angular_acceleration over the control period
                                            # that follows [rad/s^3]: the onboard loop carries the angular acceleration (the
                                            # torque's feed-forward) forward with it between packets; zero: held
geometry_msgs/Quaternion measured_orientation  # q_W_B from motion capture: resets the onboard attitude estimate (failsafe)
float64 payload_mass                           # held payload the command assumes [kg] (composite inertia onboard)
geometry_msgs/Vector3 attitude_error   # e_R itself (yaw part clamped), body frame [rad]: the onboard loop applies its own K_R,
                                       # so base station and vehicle are tuned independently
geometry_msgs/Vector3 velocity         # the vehicle's velocity the base station estimated, world [m/s]: the onboard
                                       # failsafe starts its vertical-speed estimate from the last one
geometry_msgs/Point position            # the vehicle's position the base station estimated, world [m]: the onboard
                                       # failsafe's height above the floor (with position_valid)
bool position_valid                    # false in commands that carry no position (the failsafe then has no height)
time sent                              # the base station's control tick that sent it (sim time) [s]
time deliver_at                        # set by the radio link emulator in lockstep: the instant it reaches the vehicle,
                                       # which holds it until its IMU clock gets there; zero: act on receipt
