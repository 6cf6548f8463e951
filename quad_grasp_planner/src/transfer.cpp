// Transfer trajectories: B-spline interpolation of flat boundary conditions (thesis section 6.5).
#include "quad_grasp_planner/transfer.h"

#include <cmath>

namespace quad_grasp_planner {

bool FlatBoundary::allFinite() const {
  return position.allFinite() && velocity.allFinite() && acceleration.allFinite() &&
         jerk.allFinite() && std::isfinite(yaw) && std::isfinite(yaw_rate);
}

FlatBoundary FlatBoundary::fromFlatOutput(const FlatOutput& f) {
  FlatBoundary b;
  b.position = f.position;
  b.velocity = f.velocity;
  b.acceleration = f.acceleration;
  b.jerk = f.jerk;
  b.yaw = f.yaw;
  b.yaw_rate = f.yaw_rate;
  return b;
}

bool TransferTrajectory::create(const FlatBoundary& start, const FlatBoundary& end,
                                double duration, std::string* why) {
  if (!(duration > 0.0) || !std::isfinite(duration)) {
    if (why != nullptr) *why = "transfer duration must be finite and > 0";
    return false;
  }
  if (!start.allFinite() || !end.allFinite()) {
    if (why != nullptr) *why = "non-finite transfer boundary condition";
    return false;
  }
  const auto rows = [](const FlatBoundary& b) {
    Eigen::MatrixXd m(4, 3);
    m.row(0) = b.position.transpose();
    m.row(1) = b.velocity.transpose();
    m.row(2) = b.acceleration.transpose();
    m.row(3) = b.jerk.transpose();
    return m;
  };
  const Eigen::MatrixXd yaw0 = (Eigen::MatrixXd(2, 1) << start.yaw, start.yaw_rate).finished();
  const Eigen::MatrixXd yaw1 = (Eigen::MatrixXd(2, 1) << end.yaw, end.yaw_rate).finished();
  BSpline position, yaw;
  if (!BSpline::interpolateBoundary(kPositionDegree, 0.0, duration, rows(start), rows(end),
                                    &position, why) ||
      !BSpline::interpolateBoundary(kYawDegree, 0.0, duration, yaw0, yaw1, &yaw, why)) {
    return false;
  }
  duration_ = duration;
  position_ = std::move(position);
  yaw_ = std::move(yaw);
  return true;
}

FlatOutput TransferTrajectory::evaluate(double t) const {
  const Eigen::MatrixXd p = position_.evaluate(t, 4);
  const Eigen::MatrixXd y = yaw_.evaluate(t, 2);
  FlatOutput f;
  f.position = p.row(0).transpose();
  f.velocity = p.row(1).transpose();
  f.acceleration = p.row(2).transpose();
  f.jerk = p.row(3).transpose();
  f.snap = p.row(4).transpose();
  f.yaw = y(0, 0);
  f.yaw_rate = y(1, 0);
  f.yaw_acceleration = y(2, 0);
  return f;
}

}  // namespace quad_grasp_planner
