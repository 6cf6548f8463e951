// A sampled reference trajectory (the GraspTrajectory message's points) evaluated at any time by
// linear interpolation of every flat output derivative; at its first and last sample it is those
// samples (derivatives included), before the start and after the end it holds the end point with zero
// derivatives. ROS-free.
#pragma once

#include <string>
#include <vector>

#include "quad_grasp_planner/flat_map.h"

namespace quad_se3_controller {

struct ReferenceSample {
  double time = 0.0;  // from the start of the trajectory [s]
  quad_grasp_planner::FlatOutput flat;
  int phase = 0;      // TrajectoryPoint::PHASE_*
};

class ReferenceTrajectory {
 public:
  // Samples must be finite with strictly increasing times; returns "" or what is wrong.
  std::string set(std::vector<ReferenceSample> samples);
  bool empty() const { return samples_.empty(); }
  double duration() const { return samples_.empty() ? 0.0 : samples_.back().time; }
  // Reference at time t; *active is false outside [0, duration] (a held point, zero derivatives).
  quad_grasp_planner::FlatOutput at(double t, bool* active = nullptr, int* phase = nullptr) const;
  const ReferenceSample& front() const { return samples_.front(); }
  // As at(t), with snap and yaw acceleration replaced by central differences of jerk and yaw rate over
  // [t - h, t + h]. The planner's transfer splines have continuous jerk but snap that steps at their
  // knots, and with it the planned torques and rotor forces; the motor-lag compensation cannot follow a
  // step without touching a rotor limit. The difference is exact where snap is constant and turns each
  // step into a ramp of 2 h. h <= 0: at(t).
  quad_grasp_planner::FlatOutput atSmoothed(double t, double h, bool* active = nullptr, int* phase = nullptr) const;

  // A point held still: the given position and yaw, zero derivatives.
  static quad_grasp_planner::FlatOutput hold(const Eigen::Vector3d& position, double yaw);

 private:
  std::vector<ReferenceSample> samples_;
};

}  // namespace quad_se3_controller
