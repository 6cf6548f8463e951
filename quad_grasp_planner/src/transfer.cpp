// Transfer trajectories: B-spline interpolation of flat boundary conditions (thesis section 6.5,
// the square systems A_rB P_rB = B_rB and A_psi p_psi = b_psi), solved once in normalised time.
#include "quad_grasp_planner/transfer.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>

namespace quad_grasp_planner {
namespace {

// The normalised (s in [0, 1]) splines and the inverses of their boundary-interpolation matrices.
struct NormalisedShape {
  BSpline position;
  BSpline yaw;
  Eigen::Matrix<double, 8, 8> position_inverse;
  Eigen::Matrix4d yaw_inverse;

  NormalisedShape() {
    constexpr int kP = TransferTrajectory::kPositionDegree, kY = TransferTrajectory::kYawDegree;
    constexpr int kNp = TransferTrajectory::kPositionControlPoints;
    constexpr int kNy = TransferTrajectory::kYawControlPoints;
    position = BSpline(kP, BSpline::clampedUniformKnots(kP, kNp, 0.0, 1.0), Eigen::MatrixXd::Zero(kNp, 1));
    yaw = BSpline(kY, BSpline::clampedUniformKnots(kY, kNy, 0.0, 1.0), Eigen::MatrixXd::Zero(kNy, 1));
    position_inverse = position.boundaryMatrix(kNp / 2).inverse();
    yaw_inverse = yaw.boundaryMatrix(kNy / 2).inverse();
  }
};

const NormalisedShape& shape() {
  static const NormalisedShape instance;  // thread-safe initialisation
  return instance;
}

}  // namespace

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

FlatOutput FlatBoundary::toFlatOutput() const {
  FlatOutput f;
  f.position = position;
  f.velocity = velocity;
  f.acceleration = acceleration;
  f.jerk = jerk;
  f.yaw = yaw;
  f.yaw_rate = yaw_rate;
  return f;
}

TransferTrajectory::BasisSample TransferTrajectory::basisSample(double s) {
  BasisSample b;
  b.s = std::clamp(s, 0.0, 1.0);
  b.position_basis = shape().position.basisDerivatives(b.s, 4, &b.position_span);
  b.yaw_basis = shape().yaw.basisDerivatives(b.s, 2, &b.yaw_span);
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
  // d^k/ds^k = T^k d^k/dt^k: scale the boundary derivatives into normalised time.
  const double T = duration, T2 = T * T, T3 = T2 * T;
  Eigen::Matrix<double, 8, 3> b;
  b.row(0) = start.position.transpose();
  b.row(1) = T * start.velocity.transpose();
  b.row(2) = T2 * start.acceleration.transpose();
  b.row(3) = T3 * start.jerk.transpose();
  b.row(4) = end.position.transpose();
  b.row(5) = T * end.velocity.transpose();
  b.row(6) = T2 * end.acceleration.transpose();
  b.row(7) = T3 * end.jerk.transpose();
  position_control_ = shape().position_inverse * b;
  yaw_control_ = shape().yaw_inverse * Eigen::Vector4d(start.yaw, T * start.yaw_rate, end.yaw, T * end.yaw_rate);
  duration_ = duration;
  return true;
}

FlatOutput TransferTrajectory::evaluate(const BasisSample& b) const {
  const Eigen::Matrix<double, 5, 3> d =
      b.position_basis * position_control_.middleRows<5>(b.position_span - kPositionDegree);
  const Eigen::Vector3d y = b.yaw_basis * yaw_control_.segment<3>(b.yaw_span - kYawDegree);
  const double inv = 1.0 / duration_;
  FlatOutput f;
  f.position = d.row(0).transpose();
  f.velocity = d.row(1).transpose() * inv;
  f.acceleration = d.row(2).transpose() * (inv * inv);
  f.jerk = d.row(3).transpose() * (inv * inv * inv);
  f.snap = d.row(4).transpose() * (inv * inv * inv * inv);
  f.yaw = y(0);
  f.yaw_rate = y(1) * inv;
  f.yaw_acceleration = y(2) * inv * inv;
  return f;
}

FlatOutput TransferTrajectory::evaluate(double t) const {
  return evaluate(basisSample(duration_ > 0.0 ? t / duration_ : 0.0));
}

std::array<double, 3> TransferTrajectory::interiorKnotTimes() const {
  return {0.25 * duration_, 0.5 * duration_, 0.75 * duration_};
}

BSpline TransferTrajectory::positionSpline() const {
  return BSpline(kPositionDegree,
                 BSpline::clampedUniformKnots(kPositionDegree, kPositionControlPoints, 0.0, duration_),
                 position_control_);
}

}  // namespace quad_grasp_planner
