# Flat outputs sigma = (x, y, z, psi) and their derivatives at one instant (thesis ch. 4).
# Position quantities in the world frame (z up, REP 103). All zero derivatives = hover.
geometry_msgs/Point position       # r_B of the centre of mass [m]
geometry_msgs/Vector3 velocity     # [m/s]
geometry_msgs/Vector3 acceleration # [m/s^2]
geometry_msgs/Vector3 jerk         # [m/s^3]
float64 yaw                        # psi of R = Rz(psi) Ry(theta) Rx(phi) [rad], unwrapped
float64 yaw_rate                   # [rad/s]
