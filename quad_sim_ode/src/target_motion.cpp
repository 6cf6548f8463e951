#include "quad_sim_ode/target_motion.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace quad_sim_ode {

std::string TargetMotionParams::validate() const {
  if (!position.allFinite() || !velocity.allFinite()) return "the target's position and velocity must be finite";
  if (!(velocity_random_walk >= 0.0) || !std::isfinite(velocity_random_walk)) {
    return "velocity_random_walk must be finite and >= 0 m/s per sqrt(s)";
  }
  for (size_t i = 0; i < motion.size(); ++i) {
    const TargetMotionEntry& e = motion[i];
    std::ostringstream s;
    s << "motion[" << i << "]: ";
    if (!std::isfinite(e.at) || e.at < 0.0) return s.str() + "'at' must be finite and >= 0 s";
    if (!e.value.allFinite()) return s.str() + "its velocity/acceleration must be finite";
    if (!std::isfinite(e.ramp) || e.ramp < 0.0) return s.str() + "'ramp' must be finite and >= 0 s";
    if (i > 0 && e.at < motion[i - 1].at) return s.str() + "entries must be in increasing 'at'";
  }
  return "";
}

TargetMotion::TargetMotion(const TargetMotionParams& params, unsigned seed)
    : params_(params), rng_(seed), position_(params.position), velocity_(params.velocity) {}

void TargetMotion::set(double time, const Eigen::Vector3d& position, const Eigen::Vector3d& velocity) {
  time_ = time;
  position_ = position;
  velocity_ = velocity;
  acceleration_.setZero();
  ramp_end_ = -1.0;
  next_ = params_.motion.size();
}

void TargetMotion::startEntry() {
  const TargetMotionEntry& e = params_.motion[next_++];
  ramp_end_ = -1.0;
  if (e.kind == TargetMotionEntry::Kind::kAcceleration) {
    acceleration_ = e.value;
  } else if (e.ramp > 0.0) {
    acceleration_ = (e.value - velocity_) / e.ramp;
    ramp_end_ = time_ + e.ramp;
    ramp_velocity_ = e.value;
  } else {
    acceleration_.setZero();
    velocity_ = e.value;
  }
}

void TargetMotion::advance(double t) {
  const double from = time_;
  while (time_ < t) {
    while (next_ < params_.motion.size() && params_.motion[next_].at <= time_ + 1e-12) startEntry();
    double until = t;
    if (next_ < params_.motion.size()) until = std::min(until, params_.motion[next_].at);
    if (ramp_end_ > time_) until = std::min(until, ramp_end_);
    const double h = until - time_;
    position_ += velocity_ * h + 0.5 * acceleration_ * h * h;
    velocity_ += acceleration_ * h;
    time_ = until;
    if (ramp_end_ > 0.0 && time_ >= ramp_end_ - 1e-12) {
      velocity_ = ramp_velocity_;  // exactly the entry's velocity, then constant
      acceleration_.setZero();
      ramp_end_ = -1.0;
    }
  }
  if (params_.velocity_random_walk > 0.0 && t > from) {
    const double sigma = params_.velocity_random_walk * std::sqrt(t - from);
    velocity_.x() += sigma * normal_(rng_);
    velocity_.y() += sigma * normal_(rng_);
  }
}

}  // namespace quad_sim_ode
