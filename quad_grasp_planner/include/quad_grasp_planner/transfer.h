// Transfer trajectories between two sets of flat boundary conditions (thesis section 6.5, eq.
// 6.20/6.21): a clamped degree-4 B-spline with 8 control points for the position (position,
// velocity, acceleration and jerk at both ends: C^3) and a degree-2 B-spline with 4 control points
// for the yaw (yaw and yaw rate at both ends: C^1). The duration T is the only free variable.
#pragma once

#include <Eigen/Core>
#include <string>

#include "quad_grasp_planner/bspline.h"
#include "quad_grasp_planner/flat_map.h"

namespace quad_grasp_planner {

// Flat boundary conditions of a transfer (the FlatState message): world frame.
struct FlatBoundary {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();      // [m]
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();      // [m/s]
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();  // [m/s^2]
  Eigen::Vector3d jerk = Eigen::Vector3d::Zero();          // [m/s^3]
  double yaw = 0.0;                                         // [rad]
  double yaw_rate = 0.0;                                    // [rad/s]

  bool allFinite() const;
  static FlatBoundary fromFlatOutput(const FlatOutput& f);
};

class TransferTrajectory {
 public:
  static constexpr int kPositionDegree = 4;
  static constexpr int kYawDegree = 2;

  TransferTrajectory() = default;

  // Builds the interpolating splines on [0, duration]. Returns false with a reason on bad input.
  bool create(const FlatBoundary& start, const FlatBoundary& end, double duration,
              std::string* why = nullptr);

  // Flat outputs at time t in [0, duration] (t is clamped into the interval).
  FlatOutput evaluate(double t) const;

  double duration() const { return duration_; }
  const BSpline& positionSpline() const { return position_; }
  const BSpline& yawSpline() const { return yaw_; }

 private:
  double duration_ = 0.0;
  BSpline position_;
  BSpline yaw_;
};

}  // namespace quad_grasp_planner
