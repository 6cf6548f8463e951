#include "quad_sim_ode/sim_runner.h"

#include <algorithm>
#include <cmath>

namespace quad_sim_ode {

namespace {
int every(double base_rate, double rate) { return std::max(1, static_cast<int>(std::lround(base_rate / rate))); }
}  // namespace

std::string SimRunnerParams::validate() const {
  if (!(physics_rate >= 100.0)) return "physics_rate must be >= 100 Hz";
  if (!(real_time_factor >= 0.0)) return "real_time_factor must be >= 0 (0 = as fast as possible)";
  if (!(lockstep_timeout > 0.0)) return "lockstep_timeout must be > 0 s";
  if (!(lockstep_dead_after > 0.0)) return "lockstep_dead_after must be > 0 s";
  if (!(lockstep_slack >= 0.0)) return "lockstep_slack must be >= 0 s";
  if (!(duration >= 0.0)) return "duration must be >= 0 s";
  if (!(odom_rate > 0.0)) return "odom_rate must be > 0 Hz";
  if (!(gripper_state_rate > 0.0)) return "gripper_state_rate must be > 0 Hz";
  if (!std::isfinite(clock_rate)) return "clock_rate must be finite";
  if (!initial_position.allFinite() || !std::isfinite(initial_yaw)) return "the initial state must be finite";
  const std::string target_invalid = target.validate();
  if (!target_invalid.empty()) return "target: " + target_invalid;
  return "";
}

SimRunner::SimRunner(const SimWorldParams& world, const SimRunnerParams& params)
    : params_(params),
      world_(world),
      odom_every_(every(params.physics_rate, params.odom_rate)),
      gripper_every_(every(params.physics_rate, params.gripper_state_rate)),
      clock_every_(params.clock_rate > 0.0 ? every(params.physics_rate, std::max(1.0, params.clock_rate)) : 1) {
  world_.resetHover(params.initial_position, params.initial_yaw);
  world_.setTargetMotion(params.target);
}

SimTick SimRunner::step() {
  ++k_;
  SimTick tick;
  tick.sensors = world_.step(dt());
  tick.time = world_.time();
  tick.clock = k_ % clock_every_ == 0;
  tick.odometry = k_ % odom_every_ == 0;
  const int state = static_cast<int>(world_.gripper().state());
  tick.gripper = gripper_changed_ || tick.sensors.grasped || k_ % gripper_every_ == 0 || state != last_gripper_state_;
  if (tick.gripper) {
    gripper_changed_ = false;
    last_gripper_state_ = state;
  }
  if (params_.lockstep && !tick.sensors.imu.empty()) tick.lockstep_wait_for = tick.sensors.imu.back().stamp;
  tick.done = params_.duration > 0.0 && tick.time >= params_.duration;
  return tick;
}

void SimRunner::reportProductions(const SimTick& tick, LockstepBarrier* barrier) const {
  for (const MocapSample& m : tick.sensors.mocap) barrier->produced("quad/mocap", m.stamp);
  for (const MocapSample& m : tick.sensors.target_mocap) barrier->produced("target/mocap", m.stamp);
  if (tick.gripper) barrier->produced("quad/gripper/state", tick.time);
}

void SimRunner::rotorCommand(double stamp, const Eigen::Vector4d& forces) {
  world_.setRotorCommand(forces);
  last_rotor_stamp_ = stamp;
  ++rotor_commands_;
}

std::string SimRunner::setTarget(double time, const Eigen::Vector3d& position, const Eigen::Vector3d& velocity,
                                 bool* ok) {
  *ok = position.allFinite() && velocity.allFinite() && std::isfinite(time);
  if (!*ok) return "position, velocity and stamp must be finite";
  world_.setTarget(time, position, velocity);
  return world_.gripper().holding() ? "set (ignored while held)" : "set";
}

void SimRunner::gripperCommand(bool close) {
  if (close) {
    world_.closeGripper();
  } else {
    world_.openGripper();
  }
  gripper_changed_ = true;
}

std::optional<double> SimRunner::wallDue(double t) const {
  if (!(params_.real_time_factor > 0.0)) return std::nullopt;
  return t / params_.real_time_factor;
}

}  // namespace quad_sim_ode
