# Simulator parameters (quad_sim_ode/quad_sim, private namespace). Vehicle parameters: vehicle.yaml.
physics_rate: 1000.0          # [Hz] RK4 steps of the rigid-body ODE
motor_time_constant: 0.02     # first-order rotor response [s]
linear_drag: 0.0              # [N s/m]; the thesis neglects aerodynamics
ground_height: 0.0            # [m]
lockstep_timeout: 1.0         # [wall s] lockstep: longest wait for the rotor command answering an IMU sample (after a miss: none until one comes)
lockstep_dead_after: 5.0      # [wall s] lockstep: a node owing an answer this long is stepped without until it reports again
lockstep_slack: 0.0           # [s] lockstep: sim time a node may take to handle a message unless an instant comes first
                              # (below the radio link latency: a forwarded command must be onboard before it is due)
odom_rate: 200.0              # ground truth, target odometry and tf [Hz]
gripper_state_rate: 50.0      # [Hz]
mocap:                        # Vicon
  rate: 200.0                 # [Hz]
  latency: 0.008              # [s]
  position_noise: 0.001       # [m], standard deviation per axis
  attitude_noise: 0.001745    # [rad] (0.1 deg)
  dropout_probability: 0.0
imu:
  rate: 500.0                 # [Hz]
  latency: 0.0                # [s]
  gyro_noise: 0.002           # [rad/s] per sample
  gyro_bias_walk: 0.0001      # [rad/s/sqrt(s)]
  accel_noise: 0.03           # [m/s^2] per sample
  accel_bias_walk: 0.001      # [m/s^2/sqrt(s)]
gripper:
  closing_time: 0.1           # [s] (overrides vehicle/min_grasp_duration when set)
  position_tolerance: 0.03    # |r_G - r_T| allowed during the whole closing [m]
  velocity_tolerance: 0.3     # |v_G - v_T| allowed during the whole closing [m/s]
  target_mass: 0.02           # [kg] (a light target: the thesis neglects its weight; 1 m from O_B it still
                              #  adds about 2x the vehicle's roll/pitch inertia)
