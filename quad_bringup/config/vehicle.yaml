# Vehicle parameters (thesis table 7.1): the single source for planner, controller and simulator.
# Every entry is required by the nodes that read it; a missing one stops the node with its name.
vehicle:
  mass: 0.74906                  # m [kg]
  inertia: [1.008e-2, -1.679e-4, -2.443e-10,
            -1.679e-4, 1.027e-2, -4.740e-6,
            -2.443e-10, -4.740e-6, 1.946e-2]   # J, body frame, row-major [kg m^2]
  arm_length: 0.25               # l: CoM to rotor axis [m]
  drag_to_thrust: 0.0035         # k_M / k_F [m]
  min_rotor_force: 0.0           # [N]
  max_rotor_force: 10.0          # [N]
  gripper_azimuth: 0.7853981633974483    # alpha = pi/4 [rad]
  gripper_zenith: 2.356194490192345      # beta = 3 pi/4 [rad]
  gripper_radius: 1.0            # rho [m]
  min_grasp_duration: 0.1        # T_g,min [s]
  gravity: 9.81                  # [m/s^2]
