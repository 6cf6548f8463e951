// The onboard attitude loop (thesis ch. 9): runs on every IMU sample, holds the last base-station
// command between packets, compensates the first-order motor lag, and falls back to a safe behaviour
// when packets stop: level the vehicle (gyro-propagated attitude from the last packet's measured
// orientation, optionally corrected by the accelerometer), braking its horizontal velocity, and descend at
// a controlled vertical speed (velocities from the last packet, then the accelerometer along the estimated
// body axes) until it rests on the ground, where the rotors go to their minimum.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <deque>
#include <string>
#include <utility>

#include "quad_se3_controller/se3_controller.h"

namespace quad_se3_controller {

struct OnboardParams {
  double command_timeout = 0.1;        // command age that triggers the failsafe [s]
  double failsafe_descent_rate = 0.3;   // failsafe: vertical speed setpoint, downward [m/s]
  double failsafe_velocity_gain = 2.0;  // failsafe: vertical acceleration per unit speed error [1/s]
  double failsafe_attitude_gain_scale = 1.0;  // failsafe: K_R times this while levelling (K_R and K_omega scaled to
                                              // the command's payload, as in tracking; README, "Campaigns")
  // failsafe: the horizontal velocity (the last packet's, then the accelerometer along the estimated attitude)
  // braked at failsafe_horizontal_gain [1/s] with the thrust tilted at most failsafe_max_tilt [rad]; within 1 m
  // of the floor, braked before the descent (gain 0: level only, and the vehicle coasts on at the speed the
  // link died at: 2.6-3.1 m/s in the rostests' kills, touching down 4.8-15.3 m away)
  double failsafe_horizontal_gain = 1.5;
  double failsafe_max_tilt = 0.2;
  // failsafe: an integral of the roll and pitch levelling error near level, K_R / failsafe_integral_time times
  // it (0 s: none), at most failsafe_integral_limit of torque: a moment the last command did not know of (a
  // target grasped after the link died: 0.14 N m) otherwise holds the vehicle tilted, and with the braking
  // it drifts on to hold that tilt off
  double failsafe_integral_time = 0.5;   // [s]
  double failsafe_integral_limit = 0.3;  // [N m]
  double failsafe_ground_height = 0.0;  // failsafe: z of the floor in the motion-capture frame [m]: with the
                                        // height the last packet carried, it brakes (and, where levelling
                                        // would swing the gripper into the floor, climbs) before touchdown
  // failsafe: landed once the whole descent is asked (not a hold while braking; thrust below the weight) and
  // the vertical speed estimate stays within failsafe_landed_speed of 0 for failsafe_landed_time: only the
  // floor can hold a vehicle that way.
  // The rotors then go to their minimum until packets resume (0 s: never; the loop keeps flying its
  // estimate, and a tilted estimate of a vehicle resting level takes off again within seconds)
  double failsafe_landed_speed = 0.1;  // [m/s]
  double failsafe_landed_time = 0.5;   // [s]
  double motor_time_constant = 0.02;   // rotor lag tau compensated by a lead-lag (tau s + 1)/(tau_f s + 1) [s]; 0 = off
  double motor_lead_filter = 0.006;    // tau_f [s]: the rotors then respond with this lag instead of tau. The
                                       // compensator amplifies command steps by tau / tau_f (a pure lead, tau_f -> 0,
                                       // turns every 100 Hz command step into a spike at a rotor limit)
  double thrust_preview = 0.0;         // the thrust is carried this far ahead of its command with the command's
                                       // rate [s]: the lag the compensated rotors are left with, motor_lead_filter
                                       // (0: on the command's own instant)
  double torque_preview = 0.0;         // and the torque's feed-forward (the reference's angular acceleration) this far
                                       // ahead with the command's angular_jerk [s], for the same lag (0: on the
                                       // command's instant, carried with its age only)
  double yaw_torque_preview = 0.0;     // the yaw torque's feed-forward carried this far ahead with the command's
                                       // angular_jerk [s] (0: none): the yaw torque has no motor lead, so its
                                       // rotors lag the motors' whole time constant behind the plan's
  double yaw_reserve = 0.0;            // the yaw torque moves no rotor closer than this to a limit [N] (allocate;
                                       // 0: up to the limits)
  double accel_correction_gain = 0.0;  // attitude estimator, toward the accelerometer [rad/s]; 0: gyro only

  // Empty when usable, else which parameter and what it must be.
  std::string validate() const;
};

enum class OnboardMode { kWaiting = 0, kTracking = 1, kFailsafe = 2 };
const char* toString(OnboardMode mode);

struct OnboardOutput {
  Eigen::Vector4d forces = Eigen::Vector4d::Zero();  // [N]
  OnboardMode mode = OnboardMode::kWaiting;
  bool saturated = false;
  bool landed = false;  // failsafe: on the ground, rotors at their minimum
  double command_age = 0.0;  // [s]
};

class OnboardController {
 public:
  OnboardController(const VehicleParams& vehicle, const ControllerGains& gains, const OnboardParams& params);

  // A command arrived at `now` [s]. It was computed from the motion-capture attitude measured at
  // `measurement_time` [s] (measured_attitude, which also resets the onboard estimate). The attitude
  // error K_R e_R it carries is that old: the loop brings it to the present by integrating the rate
  // error w_ref - w of the buffered gyro samples since then (small-angle propagation), and keeps
  // integrating it between packets, so the slow, delayed link carries references, not the feedback.
  void commandReceived(double now, const AttitudeCommand& command, const Eigen::Quaterniond& measured_attitude,
                       double measurement_time);
  // One IMU sample at `now` [s]: gyro [rad/s] and specific force [m/s^2], body frame.
  OnboardOutput update(double now, const Eigen::Vector3d& gyro_B, const Eigen::Vector3d& specific_force_B);

  OnboardMode mode() const { return mode_; }
  const Eigen::Quaterniond& attitudeEstimate() const { return estimator_.attitude(); }
  double verticalSpeedEstimate() const { return vertical_speed_; }
  // Height of the body origin, world z: the last packet's position, then the integrated vertical speed;
  // NaN before a packet that carried one.
  double heightEstimate() const { return have_height_ ? height_ : std::nan(""); }

 private:
  VehicleParams vehicle_;
  ControllerGains gains_;
  OnboardParams params_;
  OnboardMode mode_ = OnboardMode::kWaiting;
  AttitudeCommand command_;
  double command_time_ = -1.0;
  double last_update_ = -1.0;
  AttitudeEstimator estimator_;
  Eigen::Vector4d filtered_forces_ = Eigen::Vector4d::Zero();  // lead-lag state: allocation low-passed by tau_f
  bool have_filtered_ = false;
  Eigen::Vector3d attitude_error_ = Eigen::Vector3d::Zero();  // e_R propagated to the present
  Eigen::Vector3d kr_ = Eigen::Vector3d::Zero();             // K_R of the current command
  Eigen::Vector3d kw_ = Eigen::Vector3d::Zero();             // K_omega for its payload (tracking's and the failsafe's)
  Eigen::Vector3d torque_offset_ = Eigen::Vector3d::Zero();  // payload moment term of the command
  Eigen::Matrix3d inertia_ = Eigen::Matrix3d::Zero();        // of the vehicle with the command's payload
  Eigen::Vector3d com_offset_ = Eigen::Vector3d::Zero();     // of the vehicle with the command's payload [m]
  // The failsafe's thrust and torque for the sample at `now` (dt after the last one, gyro w): level, or
  // tilted to brake the horizontal velocity, descending; false once landed (the rotors at their minimum).
  bool failsafeWrench(double now, double dt, const Eigen::Vector3d& w, double* thrust, Eigen::Vector3d* tau);
  // The failsafe's vertical acceleration `since` seconds into the failsafe, `clearance` above the floor
  // (NaN: unknown), and the vertical speed it is after [m/s].
  double failsafeVerticalAcceleration(double clearance, double since, double* setpoint_out) const;
  // The lowest point of the vehicle (body or gripper, now and once level) above the floor [m]; NaN without
  // a height from the packets.
  double clearance(const Eigen::Matrix3d& R) const;

  double failsafe_since_ = 0.0;
  double landed_for_ = 0.0;  // [s] the failsafe's descent asked and not made
  Eigen::Vector2d levelling_integral_ = Eigen::Vector2d::Zero();  // [rad s], roll and pitch
  Eigen::Vector2d braking_ = Eigen::Vector2d::Zero();             // [m/s^2], world x y, ramped in
  bool landed_ = false;
  double height_ = 0.0;  // [m], world z of the body origin
  bool have_height_ = false;
  double vertical_speed_ = 0.0;  // estimate [m/s], world z: last packet's, then integrated accelerometer
  Eigen::Vector2d horizontal_velocity_ = Eigen::Vector2d::Zero();  // estimate [m/s], world x y: the same way
  std::deque<std::pair<double, Eigen::Vector3d>> gyro_history_;  // (stamp, w), the last 0.25 s
};

}  // namespace quad_se3_controller
