// Metrics of a flown grasp, computed from time series (ROS-free; the bag tools and rostests use them).
#pragma once

#include <Eigen/Core>
#include <vector>

namespace quad_bringup {

struct TimedPoint {
  double t = 0.0;                                     // [s]
  Eigen::Vector3d value = Eigen::Vector3d::Zero();
};

// Root mean square of |a_i - b_i| over paired samples; 0 for empty input.
double rmsError(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b);

// Maximum |a(t) - b(t)| over samples of `a` with t in [t0, t1], b linearly interpolated in time.
// Returns a negative value when no sample of `a` falls inside the window or b cannot be interpolated.
double maxErrorInWindow(const std::vector<TimedPoint>& a, const std::vector<TimedPoint>& b, double t0,
                        double t1);

// Linear interpolation of a time series (sorted by t) at t; false outside its span.
bool interpolate(const std::vector<TimedPoint>& series, double t, Eigen::Vector3d* out);

}  // namespace quad_bringup
