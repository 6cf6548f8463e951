#include "quad_se3_controller/reference_trajectory.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace quad_se3_controller {

using quad_grasp_planner::FlatOutput;

std::string ReferenceTrajectory::set(std::vector<ReferenceSample> samples) {
  if (samples.empty()) return "the trajectory has no points";
  for (size_t i = 0; i < samples.size(); ++i) {
    const FlatOutput& f = samples[i].flat;
    const bool finite = std::isfinite(samples[i].time) && f.position.allFinite() && f.velocity.allFinite() &&
                        f.acceleration.allFinite() && f.jerk.allFinite() && f.snap.allFinite() &&
                        std::isfinite(f.yaw) && std::isfinite(f.yaw_rate) && std::isfinite(f.yaw_acceleration);
    std::ostringstream s;
    if (!finite) {
      s << "point " << i << " has a non-finite value";
      return s.str();
    }
    if (i > 0 && !(samples[i].time > samples[i - 1].time)) {
      s << "point " << i << ": times must increase (" << samples[i - 1].time << " then " << samples[i].time << ")";
      return s.str();
    }
  }
  samples_ = std::move(samples);
  return "";
}

FlatOutput ReferenceTrajectory::hold(const Eigen::Vector3d& position, double yaw) {
  FlatOutput f;
  f.position = position;
  f.yaw = yaw;
  return f;
}

FlatOutput ReferenceTrajectory::at(double t, bool* active, int* phase) const {
  if (active != nullptr) *active = false;
  if (samples_.empty()) return FlatOutput();
  // Outside the samples the end point is held still; on them (within round-off) it is the planned state
  // with its derivatives: a splice (a re-plan in flight) starts moving, not from rest.
  constexpr double kRoundOff = 1e-9;  // [s]
  if (t < samples_.front().time - kRoundOff || t > samples_.back().time + kRoundOff) {
    const ReferenceSample& end = t < samples_.front().time ? samples_.front() : samples_.back();
    if (phase != nullptr) *phase = end.phase;
    return hold(end.flat.position, end.flat.yaw);
  }
  if (active != nullptr) *active = true;
  if (t <= samples_.front().time || t >= samples_.back().time || samples_.size() == 1) {
    const ReferenceSample& end = t <= samples_.front().time ? samples_.front() : samples_.back();
    if (phase != nullptr) *phase = end.phase;
    return end.flat;
  }
  const auto hi = std::upper_bound(samples_.begin(), samples_.end(), t,
                                   [](double x, const ReferenceSample& s) { return x < s.time; });
  const ReferenceSample& b = *hi;
  const ReferenceSample& a = *(hi - 1);
  const double w = (t - a.time) / (b.time - a.time);
  const auto mix = [w](const Eigen::Vector3d& x, const Eigen::Vector3d& y) { return Eigen::Vector3d((1 - w) * x + w * y); };
  FlatOutput f;
  f.position = mix(a.flat.position, b.flat.position);
  f.velocity = mix(a.flat.velocity, b.flat.velocity);
  f.acceleration = mix(a.flat.acceleration, b.flat.acceleration);
  f.jerk = mix(a.flat.jerk, b.flat.jerk);
  f.snap = mix(a.flat.snap, b.flat.snap);
  f.yaw = (1 - w) * a.flat.yaw + w * b.flat.yaw;
  f.yaw_rate = (1 - w) * a.flat.yaw_rate + w * b.flat.yaw_rate;
  f.yaw_acceleration = (1 - w) * a.flat.yaw_acceleration + w * b.flat.yaw_acceleration;
  if (phase != nullptr) *phase = a.phase;
  return f;
}

FlatOutput ReferenceTrajectory::atSmoothed(double t, double h, bool* active, int* phase) const {
  FlatOutput f = at(t, active, phase);
  if (!(h > 0.0) || samples_.empty()) return f;
  const FlatOutput before = at(t - h), after = at(t + h);
  f.snap = (after.jerk - before.jerk) / (2.0 * h);
  f.yaw_acceleration = (after.yaw_rate - before.yaw_rate) / (2.0 * h);
  return f;
}

}  // namespace quad_se3_controller
