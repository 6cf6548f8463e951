# SE(3) controller (quad_se3_controller), tuned for the table 7.1 vehicle. Loaded into the private
# namespace of both base_station and onboard_attitude (each reads what it uses).
kp: [7.0, 7.0, 9.0]        # K_p, world x y z [N/m]
kv: [4.0, 4.0, 5.0]        # K_v [N s/m]
ki: [0.0, 0.0, 0.0]        # K_i [N/(m s)]; 0 disables the integral term
integral_limit: 1.0        # |K_i int e_p| per axis [N]
kr: [2.0, 2.0, 0.4]        # K_R, body x y z [N m/rad]: roll/pitch about 14 rad/s, yaw 4.5, with the table 7.1 inertia
kw: [0.17, 0.17, 0.07]     # K_omega [N m s/rad]
max_tilt: 1.2              # limit on the angle of the desired force from vertical [rad]
min_thrust_ratio: 0.3      # floor of u1 / (m g): keeps attitude authority
max_yaw_error: 0.09        # clamp of the yaw part of e_R [rad]: yaw authority (k_M/k_F = 3.5 mm) is small; K_R's
                           # yaw times it (0.036 N m) is the most a yaw error asks (README, "Notes": "The yaw loop's gains")

# base_station
rate: 100.0                # control and command rate [Hz]
velocity_filter_alpha: 0.3 # alpha-beta velocity estimator with the known acceleration (position gain)
velocity_filter_beta: 0.03 #   (velocity gain)
max_start_distance: 0.5    # refuse trajectories starting farther from the vehicle [m]
mocap_timeout: 0.1         # stop commanding (onboard failsafe takes over) after this without poses [s]
reference_lead: 0.011      # state and reference are predicted to now + this: the radio link's mean delay [s]
                           # (pose stamps are capture instants, so the capture latency needs no parameter)
closure_gain_scale: 0.2    # K_p, K_v scale during the closure: with the gripper 1 m from the body, corrective
                           # tilts swing it the wrong way first, so the closure is flown on feed-forward mostly
closure_soft_lead: 0.6     # the gains ramp down (smoothstep) over this time before t_g [s]; 0 = a step at t_g. Long
                           # enough that the corrective tilt is gone before the closure, not swung out of it as it
                           # starts (README, "Notes": "The closure's soft lead"; 0.2 until 2026-12-24)
snap_smoothing: 0.02       # the reference's snap and yaw acceleration are central differences over +-this [s]:
                           # the transfers' snap steps at spline knots become ramps (0 = off). The launch files
                           # (snap_smoothing:=auto) keep this for C^3 transfers and set 0.01 for C^4 ones, whose snap
                           # has no steps (README, "Notes": "Less snap smoothing for C^4 plans")
max_splice_position_jump: 0.001  # a re-plan in flight must start this close to the tracked reference [m]
max_splice_velocity_jump: 0.01   # and this close in velocity [m/s]; else it is refused and the old plan flown
target_feedback_lead: 1.5   # the grasp closes the loop on the target estimate: over this lead before t_g the
                            # reference is shifted by the predicted miss (estimate minus the plan's target path),
                            # in full during the closure, back to none over the same time after it [s]; a
                            # splice carries the shift over; 0: the plan alone (campaign: closure p95 17.5 -> 9.3 mm)
max_target_correction: 0.05  # that shift at most [m]
target_estimate_timeout: 0.2 # an older estimate is not used: the shift is held [s]

# onboard_attitude
command_timeout: 0.1       # failsafe after this without commands [s]
failsafe_descent_rate: 0.3 # failsafe: level the vehicle and descend at this vertical speed [m/s] until it rests
failsafe_velocity_gain: 2.0  # failsafe: vertical acceleration per unit speed error [1/s] (the speed is estimated
                           # from the last packet's velocity, then the accelerometer)
failsafe_attitude_gain_scale: 1.0  # failsafe: K_R times this while levelling (K_R and K_omega scaled to the payload, as
                           # in tracking; 0.5 until K_omega was scaled too: the loaded loop had a damping ratio of 0.2)
failsafe_horizontal_gain: 1.5  # failsafe: brake the horizontal velocity (the last packet's, then the accelerometer's) at
failsafe_max_tilt: 0.2     #   this gain [1/s], tilting at most this [rad] (gain 0: level only, coasting on)
failsafe_integral_time: 0.5  # failsafe: K_R / this times the integral of the roll and pitch levelling error [s] (0: none),
failsafe_integral_limit: 0.3 #   at most this torque [N m]: for a moment the last command did not know of
failsafe_landed_speed: 0.1 # failsafe: landed when a descent is asked and the vertical speed estimate stays within this
failsafe_landed_time: 0.5  #   of 0 for this long [m/s, s]: rotors at their minimum until commands resume (0 s: never)
believed_motor_time_constant: 0.02  # the rotor lag the controller believes in, compensated by a lead-lag [s]; the base station
                           # leaves a place's payload out of the commands that act from this long before its release
                           # (0 = off; the simulator's truth is sim.yaml's motor_time_constant)
motor_lead_filter: 0.006   # the lag the rotors are left with [s]; command steps are amplified by 0.02/0.006
thrust_preview: 0.006      # the thrust carried this far ahead of its command with its rate [s]: the lag the compensated
                           # rotors are left with (motor_lead_filter; in process, 5 seeds x 9, 3 and 6 ms: 6 the better)
torque_preview: 0.006      # and the roll and pitch torque's feed-forward, with the command's angular_jerk [s], for the
                           # same lag (not the yaw torque; README, "Notes": the picks' attitude error at 10 + 5 points)
yaw_torque_preview: 0.01   # the yaw torque's feed-forward, with the command's angular_jerk [s]: the yaw has no motor
                           # lead, so its rotors lag the whole 20 ms (0: none; README, "Notes": "The yaw torque, previewed")
yaw_reserve: 0.5           # the yaw torque moves no rotor closer than this to a limit [N] (0: up to the limits); the yaw
                           # takes what thrust and roll/pitch leave short of [0.5, 9.5] N (README, "Notes": "The yaw's reserve")
accel_correction_gain: 0.0 # attitude estimate for the failsafe, toward the accelerometer [rad/s]. 0: the gyro alone
                           # from the last packet's measured attitude. A multirotor's specific force points along its
                           # thrust whatever its tilt, so the correction pulled the estimate level while the vehicle
                           # hung tilted (holding a target the last packet did not know of): 0.16 rad, and a vertical
                           # speed estimate 0.3 m/s off after 2 s
failsafe_ground_height: 0.0  # failsafe: z of the floor in the motion-capture frame [m]; with the height the packets
                           # carry, the failsafe brakes before touchdown and climbs while levelling would swing the
                           # gripper into the floor
believed_payload_mass: 0.02  # the mass of a held target the controller believes in [kg] (the truth is sim.yaml's
                           # gripper/target_mass): its weight and
                           # gravity moment are fed forward while the gripper reports holding, and the
                           # mission plans the loaded legs (pick departures, place approaches) for it

# target_tracker (/target/mocap/pose -> /target/estimate): constant-velocity Kalman filter
target_estimator:
  position_noise: 0.001      # standard deviation of a motion-capture position, per axis [m] (sim.yaml's mocap)
  acceleration_noise: 1.0e-4 # white-acceleration spectral density [m^2/s^3]: larger follows velocity changes
                             # faster and is noisier (1e-4: 3.4 mm/s per axis, within 5 mm/s 0.4 s after a 0.2 s
                             # ramp of 1.5 m/s^2; 0.003: 12 mm/s and 0.12 s)
  initial_velocity_std: 2.0  # a new track's velocity uncertainty [m/s]
  max_innovation: 0.5        # a pose farther than this from the prediction is rejected [m]
  timeout: 0.2               # no accepted pose for this long: the target is lost, no plan is made from it [s]
