// Motion capture, IMU and gripper models (see sensors.h).
#include "quad_sim_ode/sensors.h"

#include <cmath>

namespace quad_sim_ode {

MocapSensor::MocapSensor(const MocapParams& params, unsigned seed) : params_(params), rng_(seed) {}

void MocapSensor::update(double now, const SimState& truth, std::vector<MocapSample>* ready) {
  const double period = 1.0 / params_.rate;
  while (next_index_ * period <= now + 1e-9) {
    const double stamp = next_index_ * period;
    ++next_index_;
    if (uniform_(rng_) < params_.dropout_probability) {
      ++dropped_;
      continue;
    }
    MocapSample s;
    s.stamp = stamp;
    s.position = truth.position + params_.position_noise *
                                      Eigen::Vector3d(normal_(rng_), normal_(rng_), normal_(rng_));
    const Eigen::Vector3d rotation =
        params_.attitude_noise * Eigen::Vector3d(normal_(rng_), normal_(rng_), normal_(rng_));
    const double angle = rotation.norm();
    const Eigen::Quaterniond noise =
        angle > 0.0 ? Eigen::Quaterniond(Eigen::AngleAxisd(angle, rotation / angle)) : Eigen::Quaterniond::Identity();
    s.attitude = (truth.attitude * noise).normalized();
    line_.push(stamp + params_.latency, s);
  }
  line_.popReady(now, ready);
}

ImuSensor::ImuSensor(const ImuParams& params, unsigned seed) : params_(params), rng_(seed) {}

void ImuSensor::update(double now, const Eigen::Vector3d& omega_B, const Eigen::Vector3d& specific_force_B,
                       std::vector<ImuSample>* ready) {
  const double period = 1.0 / params_.rate;
  while (next_index_ * period <= now + 1e-9) {
    const double stamp = next_index_ * period;
    ++next_index_;
    const auto noise = [this]() { return Eigen::Vector3d(normal_(rng_), normal_(rng_), normal_(rng_)); };
    gyro_bias_ += params_.gyro_bias_walk * std::sqrt(period) * noise();
    accel_bias_ += params_.accel_bias_walk * std::sqrt(period) * noise();
    ImuSample s;
    s.stamp = stamp;
    s.angular_velocity = omega_B + gyro_bias_ + params_.gyro_noise * noise();
    s.linear_acceleration = specific_force_B + accel_bias_ + params_.accel_noise * noise();
    line_.push(stamp + params_.latency, s);
  }
  line_.popReady(now, ready);
}

void Gripper::close(double now) {
  if (state_ != State::kOpen) return;
  state_ = State::kClosing;
  closing_since_ = now;
  rule_held_ = true;
  max_position_error_ = 0.0;
}

void Gripper::open() {
  state_ = State::kOpen;
  holding_ = false;
}

bool Gripper::update(double now, const Eigen::Vector3d& r_g, const Eigen::Vector3d& v_g,
                     const Eigen::Vector3d& r_t, const Eigen::Vector3d& v_t) {
  position_error_ = holding_ ? 0.0 : (r_g - r_t).norm();
  velocity_error_ = holding_ ? 0.0 : (v_g - v_t).norm();
  if (state_ != State::kClosing) return false;
  max_position_error_ = std::max(max_position_error_, position_error_);
  if (position_error_ > params_.position_tolerance || velocity_error_ > params_.velocity_tolerance) {
    rule_held_ = false;
  }
  if (now - closing_since_ >= params_.closing_time - 1e-9) {
    state_ = State::kClosed;
    holding_ = rule_held_;
    return holding_;
  }
  return false;
}

}  // namespace quad_sim_ode
