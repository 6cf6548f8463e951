// Onboard attitude loop with command hold, motor-lag lead and failsafe (see onboard_controller.h).
#include "quad_se3_controller/onboard_controller.h"

#include <algorithm>
#include <cmath>

namespace quad_se3_controller {

const char* toString(OnboardMode mode) {
  switch (mode) {
    case OnboardMode::kWaiting: return "waiting";
    case OnboardMode::kTracking: return "tracking";
    case OnboardMode::kFailsafe: return "failsafe";
  }
  return "unknown";
}

OnboardController::OnboardController(const VehicleParams& vehicle, const ControllerGains& gains,
                                     const OnboardParams& params)
    : vehicle_(vehicle), gains_(gains), params_(params), estimator_(params.accel_correction_gain) {}

std::string OnboardParams::validate() const {
  if (!(command_timeout > 0.0)) return "command_timeout must be > 0 s";
  if (!(failsafe_descent_rate >= 0.0 && failsafe_descent_rate <= 3.0)) return "failsafe_descent_rate must be in [0, 3] m/s";
  if (!(failsafe_velocity_gain > 0.0)) return "failsafe_velocity_gain must be > 0 1/s";
  if (!(motor_time_constant >= 0.0)) return "believed_motor_time_constant must be >= 0 s";
  if (!(motor_lead_filter > 0.0)) return "motor_lead_filter must be > 0 s";
  if (!(thrust_preview >= 0.0)) return "thrust_preview must be >= 0 s";
  if (!(torque_preview >= 0.0)) return "torque_preview must be >= 0 s";
  if (!(yaw_torque_preview >= 0.0 && yaw_torque_preview <= 0.1)) return "yaw_torque_preview must be in [0, 0.1] s";
  if (!(yaw_reserve >= 0.0 && yaw_reserve <= 2.5)) return "yaw_reserve must be in [0, 2.5] N";
  if (!(failsafe_attitude_gain_scale > 0.0 && failsafe_attitude_gain_scale <= 1.0)) {
    return "failsafe_attitude_gain_scale must lie in (0, 1]";
  }
  if (!(accel_correction_gain >= 0.0)) return "accel_correction_gain must be >= 0 rad/s";
  if (!(failsafe_landed_speed > 0.0)) return "failsafe_landed_speed must be > 0 m/s";
  if (!(failsafe_horizontal_gain >= 0.0)) return "failsafe_horizontal_gain must be >= 0 1/s (0: level only)";
  if (!(failsafe_max_tilt >= 0.0 && failsafe_max_tilt < 1.2)) return "failsafe_max_tilt must lie in [0, 1.2) rad";
  if (!(failsafe_integral_time >= 0.0)) return "failsafe_integral_time must be >= 0 s (0: no integral)";
  if (!(failsafe_integral_limit >= 0.0)) return "failsafe_integral_limit must be >= 0 N m";
  if (!(failsafe_landed_time >= 0.0)) return "failsafe_landed_time must be >= 0 s (0: never)";
  return "";
}

void OnboardController::commandReceived(double now, const AttitudeCommand& command,
                                        const Eigen::Quaterniond& measured_attitude, double measurement_time) {
  // A payload picked up or released steps the wrench (its moment about the shifted centre of mass):
  // the physics needs that step as it is, so the lead-lag restarts instead of amplifying it.
  if (command.payload_mass != command_.payload_mass) have_filtered_ = false;
  command_ = command;
  // A command cannot arrive before the motion-capture instant it was computed from. Before the first
  // IMU sample the loop's own clock is unknown (the node passes 0), and on a host that sees the IMU
  // stream later than the first packets a command stamped against 0 would already be seconds old:
  // a false FAILSAFE at start-up.
  now = std::max(now, measurement_time);
  command_time_ = now;
  // The command carries e_R itself: the gains applied to it are this loop's own (K_R, scaled to the
  // loaded inertia with a payload), plus the thrust's moment about the shifted centre of mass.
  kr_ = gains_.kr;
  kw_ = gains_.kw;
  const VehicleParams loaded = vehicle_.withPayload(command.payload_mass);
  inertia_ = loaded.inertia;
  torque_offset_.setZero();
  com_offset_.setZero();
  if (command.payload_mass > 0.0) {
    const ControllerGains scaled = scaledForInertia(gains_, vehicle_.inertia, loaded.inertia);
    kr_ = scaled.kr;
    kw_ = scaled.kw;  // as onboardTorque's: both gains follow the inertia, or the loaded loop loses its damping
    com_offset_ = loaded.com_offset;
    torque_offset_ = com_offset_.cross(command.thrust * Eigen::Vector3d::UnitZ());
  }
  if (command.velocity_W.allFinite()) {
    vertical_speed_ = command.velocity_W.z();
    horizontal_velocity_ = command.velocity_W.head<2>();
  }
  if (command.has_position && command.position_W.allFinite()) {
    height_ = command.position_W.z();
    have_height_ = true;
  }
  attitude_error_ = command.attitude_error_B;
  // e_R compares the attitude measured at `measurement_time` with the reference for the instant the
  // command takes effect (the base station evaluates it one mean link delay ahead), i.e. for now. Only
  // the attitude is old: bring it to now with the gyro samples in between (rectangle rule). Adding the
  // reference's own motion here as well would put the reference ahead by the whole latency.
  // The failsafe's estimate restarts from the measured attitude, brought to now the same way: reset to
  // the measurement alone it lagged the vehicle by its rate times the latency (0.033 rad after a kill in
  // a closure turning at 1.7 rad/s), and the failsafe then held that tilt all the way down.
  const bool measured = measured_attitude.coeffs().allFinite() && measured_attitude.norm() > 0.5;
  if (measured) estimator_.reset(measured_attitude);
  for (size_t i = 0; i < gyro_history_.size(); ++i) {
    const double t = gyro_history_[i].first;
    const double next = i + 1 < gyro_history_.size() ? gyro_history_[i + 1].first : now;
    if (next <= measurement_time || t >= now) continue;
    const double span = std::min(next, now) - std::max(t, measurement_time);
    if (span <= 0.0) continue;
    attitude_error_ -= gyro_history_[i].second * span;
    if (measured) estimator_.propagate(span, gyro_history_[i].second);
  }
}

double OnboardController::clearance(const Eigen::Matrix3d& R) const {
  if (!have_height_) return std::nan("");
  // The gripper hangs below the body: levelling a tilted vehicle can swing it down.
  const Eigen::Vector3d r_G = vehicle_.gripperOffsetBody();
  return height_ + std::min({0.0, (R * r_G).z(), r_G.z()}) - params_.failsafe_ground_height;
}

double OnboardController::failsafeVerticalAcceleration(double clearance, double since, double* setpoint_out) const {
  // Braked first, then down, where the floor is near (within 1 m, or unknown): the descent slows to a hold
  // while the horizontal speed is above 0.3-0.8 m/s (with the braking on). Descending at once, a link lost
  // low in a fast approach touched down at 1.5 m/s sideways; higher up there is time to brake on the way.
  const double moving = params_.failsafe_horizontal_gain > 0.0 ? horizontal_velocity_.norm() : 0.0;
  const bool near = !(clearance >= 1.0);  // (NaN without a height: near)
  double& setpoint = *setpoint_out;
  setpoint = -params_.failsafe_descent_rate * (near ? std::clamp((0.8 - moving) / 0.5, 0.0, 1.0) : 1.0);
  if (!have_height_) return params_.failsafe_velocity_gain * (setpoint - vertical_speed_);
  // Where levelling would put the gripper into the floor, climb while the vehicle levels (the first
  // second); then descend.
  constexpr double kClimbBelow = 0.15, kClimbRate = 0.15, kClimbTime = 1.0;  // [m], [m/s], [s]
  if (clearance < kClimbBelow && since < kClimbTime) setpoint = kClimbRate;
  // Still moving sideways this close to the floor: up to where the braking tilts enough (it is faded out
  // over the last half metre, to land level), rather than holding where it cannot brake.
  constexpr double kBrakingRoom = 0.35, kRegainRate = 0.15;  // [m], [m/s]
  if (moving > 0.3 && clearance < kBrakingRoom) setpoint = std::max(setpoint, kRegainRate);
  double a_z = params_.failsafe_velocity_gain * (setpoint - vertical_speed_);
  // Falling faster than the setpoint with little room left: brake to it within the clearance (less a
  // 5 cm reserve), whatever the speed gain alone would do.
  if (vertical_speed_ < setpoint) {
    const double room = std::max(clearance - 0.05, 0.02);
    a_z = std::max(a_z, (vertical_speed_ * vertical_speed_ - setpoint * setpoint) / (2.0 * room));
  }
  return a_z;
}

bool OnboardController::failsafeWrench(double now, double dt, const Eigen::Vector3d& w, double* thrust,
                                       Eigen::Vector3d* tau) {
  // Level at the estimated yaw (or tilted to brake), descend at failsafe_descent_rate (vertical speed
  // control on the estimate, for the vehicle with the payload the last command carried).
  const double hover = vehicle_.mass * vehicle_.gravity;
  if (mode_ != OnboardMode::kFailsafe) {
    failsafe_since_ = now;
    levelling_integral_.setZero();
    braking_.setZero();
  }
  mode_ = OnboardMode::kFailsafe;
  const Eigen::Matrix3d R = estimator_.attitude().toRotationMatrix();
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  const double mass = vehicle_.mass + std::max(0.0, command_.payload_mass);
  const double room = clearance(R);  // NaN without a height
  double setpoint = 0.0;
  const double a_z = failsafeVerticalAcceleration(room, now - failsafe_since_, &setpoint);
  // Landed: the descent asked (nearly the whole descent rate: not a hold while braking) and not made. In
  // the air an asked -0.6 m/s^2 (the speed gain at rest) moves the estimate past the threshold within
  // 0.2 s; resting on the floor, the estimate drifts only by what its attitude is off (g (1 - cos) per
  // second: 0.07-0.14 rad lifted the vehicle off again 9 s after its touchdown).
  const bool descending = params_.failsafe_descent_rate > 0.0 && setpoint <= -0.8 * params_.failsafe_descent_rate;
  landed_for_ = descending && a_z < 0.0 && std::abs(vertical_speed_) < params_.failsafe_landed_speed ? landed_for_ + dt : 0.0;
  if (params_.failsafe_landed_time > 0.0 && landed_for_ >= params_.failsafe_landed_time) landed_ = true;
  if (landed_) return false;
  *thrust = std::clamp(mass * (vehicle_.gravity + a_z) / std::max(R(2, 2), 0.5), 0.3 * hover, 2.5 * hover);
  // The attitude: level at the estimated yaw, tilted to brake the horizontal velocity (at most
  // failsafe_max_tilt; the thrust above keeps the vertical acceleration whatever the tilt).
  const double lift = std::max(vehicle_.gravity + a_z, 0.1 * vehicle_.gravity);
  Eigen::Vector2d a_h = -params_.failsafe_horizontal_gain * horizontal_velocity_;
  // Level over the last 50 cm above the floor: a vehicle still turning at the touchdown swings its 1 m
  // gripper into the floor faster than it descends.
  double most = lift * std::tan(params_.failsafe_max_tilt);
  if (std::isfinite(room)) most *= std::clamp((room - 0.15) / 0.35, 0.0, 1.0);
  if (a_h.norm() > most) a_h *= most / a_h.norm();
  // ramped in (and following) over 0.2 s: a step of the desired tilt would overshoot it
  braking_ += (1.0 - std::exp(-dt / 0.2)) * (a_h - braking_);
  const Eigen::Vector3d z_d = Eigen::Vector3d(braking_.x(), braking_.y(), lift).normalized();
  const Eigen::Vector3d y_c(-std::sin(yaw), std::cos(yaw), 0.0);
  Eigen::Matrix3d R_d;
  R_d.col(0) = y_c.cross(z_d).normalized();  // as the flat map's yaw: x_B . y_C = 0
  R_d.col(1) = z_d.cross(R_d.col(0));
  R_d.col(2) = z_d;
  // K_R and K_omega both scaled to the loaded inertia, as in tracking: with K_R scaled and K_omega not, a held
  // target (three times the roll and pitch inertia at 1 m) left the levelling a damping ratio of 0.2.
  const Eigen::Vector3d e_R = clampYawError(attitudeError(R, R_d), gains_);
  Eigen::Vector3d& torque = *tau;
  torque = params_.failsafe_attitude_gain_scale * kr_.cwiseProduct(e_R) - kw_.cwiseProduct(w) + w.cross(inertia_ * w) +
           com_offset_.cross(*thrust * Eigen::Vector3d::UnitZ());
  if (params_.failsafe_integral_time > 0.0) {
    // Integrated only near level: through a levelling from a large tilt it would wind up and overshoot.
    constexpr double kIntegrateBelow = 0.1;  // [rad]
    const Eigen::Vector2d gain = kr_.head<2>() / params_.failsafe_integral_time;
    if (e_R.head<2>().norm() < kIntegrateBelow) levelling_integral_ += dt * e_R.head<2>();
    const Eigen::Vector2d limit = params_.failsafe_integral_limit * gain.cwiseInverse();
    levelling_integral_ = levelling_integral_.cwiseMax(-limit).cwiseMin(limit);
    torque.head<2>() += gain.cwiseProduct(levelling_integral_);
  }
  return true;
}

OnboardOutput OnboardController::update(double now, const Eigen::Vector3d& gyro,
                                        const Eigen::Vector3d& specific_force) {
  OnboardOutput out;
  const double dt = last_update_ >= 0.0 ? std::clamp(now - last_update_, 0.0, 0.05) : 0.0;
  last_update_ = now;
  const Eigen::Vector3d w = gyro.allFinite() ? gyro : Eigen::Vector3d::Zero();
  gyro_history_.emplace_back(now, w);
  while (!gyro_history_.empty() && gyro_history_.front().first < now - 0.25) gyro_history_.pop_front();
  const Eigen::Vector3d f = specific_force.allFinite() ? specific_force : Eigen::Vector3d::Zero();
  estimator_.update(dt, w, f);
  // Vertical speed between packets (and after them): the specific force along the estimated attitude.
  const Eigen::Vector3d f_W = estimator_.attitude() * f;
  vertical_speed_ += dt * (f_W.z() - vehicle_.gravity);
  horizontal_velocity_ += dt * f_W.head<2>();
  if (have_height_) height_ += dt * vertical_speed_;
  const Eigen::Matrix3d& J = vehicle_.inertia;
  const double hover = vehicle_.mass * vehicle_.gravity;
  double thrust = hover;
  Eigen::Vector3d tau;
  if (command_time_ < 0.0) {
    mode_ = OnboardMode::kWaiting;  // before the first packet: hover thrust, damp the rates
    tau = -gains_.kw.cwiseProduct(w) + w.cross(J * w);
  } else {
    out.command_age = now - command_time_;
    if (out.command_age <= params_.command_timeout) {
      mode_ = OnboardMode::kTracking;
      landed_ = false;
      landed_for_ = 0.0;
      // The thrust too: a fast maneuver's changes by tens of N/s, and held it would lag by half a packet.
      // And thrust_preview further ahead, for the lag the compensated rotors are left with (tau_f): in a
      // pull-up before a closure (jerk ~50 m/s^3) the body fell 15-19 mm behind in z, which the closure
      // inherited (README, "Notes on the mathematics and the control").
      thrust = command_.thrust + command_.thrust_rate * (out.command_age + params_.thrust_preview);
      // Between packets the reference keeps turning: its rate is extrapolated with the command's angular
      // acceleration (held, it would drift e_R by omega_dot dt^2 / 2 until the next packet re-syncs it, a
      // step that a dropped packet doubles), and that acceleration, the torque's feed-forward, with the
      // rate the command gives for the period that follows: held, it lags the plan's by half a packet,
      // and where a fast transfer's reverses (30-90 rad/s^2 in 40 ms) the body fell 0.4 rad/s behind the
      // reference rate and the feedback that caught up drove rotors to their limits (README, "Notes on the
      // mathematics and the control").
      AttitudeCommand present = command_;
      const double age = out.command_age;
      const Eigen::Vector3d& jerk = command_.omega_ddot_ref_B;
      present.omega_ref_B = command_.omega_ref_B + command_.omega_dot_ref_B * age + 0.5 * jerk * age * age;
      present.omega_dot_ref_B = command_.omega_dot_ref_B + jerk * age;
      attitude_error_ += (present.omega_ref_B - w) * dt;
      attitude_error_ = clampYawError(attitude_error_, gains_);
      present.attitude_torque_B = kr_.cwiseProduct(attitude_error_) + torque_offset_;
      tau = onboardTorque(inertia_, kw_, present, w);  // the command's loaded inertia and K_omega
      // torque_preview: the feed-forward's roll and pitch torque carried further ahead, as the thrust, for the
      // lag the compensated rotors are left with; not the yaw torque (as the motor lead below: its allocation
      // gain would turn a previewed step, a closure -> departure junction's, into a rotor limit), and as a
      // torque: a loaded vehicle's products of inertia would turn roll and pitch acceleration into yaw torque.
      if (params_.torque_preview > 0.0) {
        const Eigen::Vector3d lead = inertia_ * (params_.torque_preview * jerk);
        tau.head<2>() += lead.head<2>();
      }
      // yaw_torque_preview: the yaw torque's feed-forward alone, by its own time (the yaw has no motor lead, so
      // its rotors lag the motors' whole time constant); the feedback is not previewed, so its steps stay steps.
      if (params_.yaw_torque_preview > 0.0) tau.z() += (inertia_ * (params_.yaw_torque_preview * jerk)).z();
    } else {
      if (!failsafeWrench(now, dt, w, &thrust, &tau)) {
        have_filtered_ = false;  // the lead-lag restarts from rest when packets resume
        out.forces.setConstant(vehicle_.min_rotor_force);
        out.mode = mode_;
        out.landed = true;
        return out;
      }
    }
  }
  const Allocation a = allocate(vehicle_, thrust, tau, params_.yaw_reserve);
  out.saturated = a.saturated;
  out.forces = a.forces;
  // Lead-lag for the first-order motor lag: F_cmd = F_f + (tau / tau_f)(F - F_f), F_f = F low-passed by tau_f,
  // is (tau s + 1)/(tau_f s + 1) F, so the rotors follow F with the lag tau_f. The lead part is scaled down as
  // a whole where it would leave [F_min, F_max]: clipping single rotors would bias the wrench (the yaw torque
  // first, the rotors near F_min being the ones that make it).
  if (params_.motor_time_constant > 0.0) {
    if (!have_filtered_) filtered_forces_ = a.forces;
    have_filtered_ = true;
    const double tau_f = std::max(params_.motor_lead_filter, 1e-4);
    // Thrust and roll/pitch only: the yaw loop is far slower than the rotors, and its allocation gain
    // 1 / (4 k_M/k_F) = 71 N per N m would turn every small step of the yaw torque into a rotor limit.
    const Eigen::Vector4d step = vehicle_.wrenchFromRotorForces(a.forces - filtered_forces_);
    const Eigen::Vector4d lead = (params_.motor_time_constant / tau_f - 1.0) *
                                 vehicle_.rotorForcesFromWrench(step(0), Eigen::Vector3d(step(1), step(2), 0.0));
    double scale = 1.0;
    for (int i = 0; i < 4; ++i) {
      if (lead(i) > 1e-12) scale = std::min(scale, (vehicle_.max_rotor_force - a.forces(i)) / lead(i));
      if (lead(i) < -1e-12) scale = std::min(scale, (vehicle_.min_rotor_force - a.forces(i)) / lead(i));
    }
    out.forces = a.forces + std::clamp(scale, 0.0, 1.0) * lead;
    filtered_forces_ += (1.0 - std::exp(-dt / tau_f)) * (a.forces - filtered_forces_);
  }
  out.mode = mode_;
  return out;
}

}  // namespace quad_se3_controller
