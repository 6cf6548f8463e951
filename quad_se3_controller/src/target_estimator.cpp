#include "quad_se3_controller/target_estimator.h"

#include <cmath>
#include <sstream>

namespace quad_se3_controller {

std::string TargetEstimatorParams::validate() const {
  if (!(position_noise > 0.0) || !std::isfinite(position_noise)) return "target_estimator/position_noise must be > 0 m";
  if (!(acceleration_noise > 0.0) || !std::isfinite(acceleration_noise)) {
    return "target_estimator/acceleration_noise must be > 0 m^2/s^3";
  }
  if (!(initial_velocity_std > 0.0) || !std::isfinite(initial_velocity_std)) {
    return "target_estimator/initial_velocity_std must be > 0 m/s";
  }
  if (!(max_innovation > 0.0)) return "target_estimator/max_innovation must be > 0 m";
  if (!(timeout > 0.0) || !std::isfinite(timeout)) return "target_estimator/timeout must be > 0 s";
  return "";
}

TargetEstimator::TargetEstimator(const TargetEstimatorParams& params) : params_(params) {}

std::string TargetEstimator::update(double stamp, const Eigen::Vector3d& z) {
  std::ostringstream why;
  if (!std::isfinite(stamp) || !z.allFinite()) {
    ++rejected_;
    return "a non-finite target pose";
  }
  TargetEstimate& e = estimate_;
  const double r = params_.position_noise * params_.position_noise;
  if (!initialised_ || stamp - e.stamp > params_.timeout) {
    // A new track: the position measured, the velocity unknown.
    const long track = e.track + 1;
    e = TargetEstimate();
    e.track = track;
    e.stamp = stamp;
    e.position = z;
    e.position_variance.setConstant(r);
    e.velocity_variance.setConstant(params_.initial_velocity_std * params_.initial_velocity_std);
    initialised_ = true;
    ++accepted_;
    return "";
  }
  const double h = stamp - e.stamp;
  if (!(h > 0.0)) {
    ++rejected_;
    why << "a target pose stamped " << stamp << " s, not after the last one (" << e.stamp << " s)";
    return why.str();
  }
  const Eigen::Vector3d predicted = e.position + e.velocity * h;
  const double innovation = (z - predicted).norm();
  if (innovation > params_.max_innovation) {
    ++rejected_;
    why << "a target pose " << innovation << " m from the prediction (limit " << params_.max_innovation << " m)";
    return why.str();
  }
  const double q = params_.acceleration_noise;
  for (int i = 0; i < 3; ++i) {
    // Predict: F = [1 h; 0 1], Q = q [h^3/3 h^2/2; h^2/2 h].
    double pp = e.position_variance(i) + 2 * h * e.covariance(i) + h * h * e.velocity_variance(i) + q * h * h * h / 3;
    double pv = e.covariance(i) + h * e.velocity_variance(i) + q * h * h / 2;
    double vv = e.velocity_variance(i) + q * h;
    // Update with H = [1 0].
    const double s = pp + r, k_p = pp / s, k_v = pv / s;
    const double nu = z(i) - predicted(i);
    e.position(i) = predicted(i) + k_p * nu;
    e.velocity(i) += k_v * nu;
    vv -= k_v * pv;
    pv *= 1.0 - k_p;  // (1 - k_p) pv
    pp *= 1.0 - k_p;
    e.position_variance(i) = pp;
    e.covariance(i) = pv;
    e.velocity_variance(i) = vv;
  }
  e.stamp = stamp;
  ++accepted_;
  return "";
}

}  // namespace quad_se3_controller
