// The target as the base station knows it: a constant-velocity Kalman filter on its motion-capture
// positions (one 2-state filter per world axis: the axes decouple under a white-acceleration model).
// It gates what it is fed: a non-finite pose, or one farther from the prediction than max_innovation
// (a jump of metres between samples: a marker swap, a reflection), is rejected with a reason and does
// not reach the estimate. A target not seen for `timeout` (no accepted pose) is lost: its estimate is
// no longer fresh, and the next accepted pose starts a new track. ROS-free; time is sim time [s].
#pragma once

#include <Eigen/Core>
#include <string>

namespace quad_se3_controller {

struct TargetEstimatorParams {
  double position_noise = 0.001;       // standard deviation of a motion-capture position, per axis [m]
  double acceleration_noise = 1e-4;    // white-acceleration spectral density, per axis [m^2/s^3]: how fast the
                                       // target may change its velocity; with 1 mm poses at 200 Hz the velocity
                                       // settles (within 5 mm/s) 0.4 s after a 0.2 s ramp of 1.5 m/s^2, its noise
                                       // is 3.4 mm/s per axis (0.003: 0.12 s and 12 mm/s)
  double initial_velocity_std = 2.0;   // a new track's velocity uncertainty [m/s]
  double max_innovation = 0.5;         // a pose this far from the prediction is rejected [m]
  double timeout = 0.2;                // no accepted pose for this long: the target is lost [s]
  std::string validate() const;
};

struct TargetEstimate {
  double stamp = 0.0;                                  // of the last accepted pose [s]
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // at stamp, world [m]
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // [m/s]
  Eigen::Vector3d position_variance = Eigen::Vector3d::Zero();  // per axis [m^2]
  Eigen::Vector3d velocity_variance = Eigen::Vector3d::Zero();  // [m^2/s^2]
  Eigen::Vector3d covariance = Eigen::Vector3d::Zero();         // position-velocity, per axis [m^2/s]
  long track = 0;  // increments with every new track (a lost target found again)
  // The position predicted at `time` [s].
  Eigen::Vector3d positionAt(double time) const { return position + velocity * (time - stamp); }
};

class TargetEstimator {
 public:
  explicit TargetEstimator(const TargetEstimatorParams& params);

  // A pose captured at `stamp`. "" when accepted; otherwise why it was rejected (the estimate is
  // unchanged). Out-of-order and repeated stamps are rejected too.
  std::string update(double stamp, const Eigen::Vector3d& position);

  bool initialised() const { return initialised_; }
  // Seen within `timeout` of `now` [s].
  bool fresh(double now) const { return initialised_ && now - estimate_.stamp <= params_.timeout; }
  const TargetEstimate& estimate() const { return estimate_; }
  long accepted() const { return accepted_; }
  long rejected() const { return rejected_; }

 private:
  TargetEstimatorParams params_;
  bool initialised_ = false;
  TargetEstimate estimate_;
  long accepted_ = 0, rejected_ = 0;
};

}  // namespace quad_se3_controller
