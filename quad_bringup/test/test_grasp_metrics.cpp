#include <gtest/gtest.h>

#include "quad_bringup/grasp_metrics.h"

namespace quad_bringup {
namespace {

TEST(GraspMetrics, RmsOfAConstantOffsetIsTheOffset) {
  std::vector<Eigen::Vector3d> a(10, Eigen::Vector3d(1, 2, 3)), b(10, Eigen::Vector3d(1, 2, 3.5));
  EXPECT_NEAR(rmsError(a, b), 0.5, 1e-12);
  EXPECT_EQ(rmsError({}, {}), 0.0);
}

TEST(GraspMetrics, MaxErrorInWindowInterpolatesTheReference) {
  // Reference moves at 1 m/s along x; the measured point lags it by 1 cm, except one outlier outside
  // the window.
  std::vector<TimedPoint> ref, meas;
  for (int i = 0; i <= 100; ++i) ref.push_back({i * 0.01, Eigen::Vector3d(i * 0.01, 0, 0)});
  for (int i = 0; i <= 33; ++i) {
    const double t = i * 0.03 + 0.005;
    meas.push_back({t, Eigen::Vector3d(t - 0.01, 0, 0)});
  }
  meas.push_back({0.9, Eigen::Vector3d(5, 0, 0)});
  std::sort(meas.begin(), meas.end(), [](const TimedPoint& x, const TimedPoint& y) { return x.t < y.t; });
  EXPECT_NEAR(maxErrorInWindow(meas, ref, 0.1, 0.8), 0.01, 1e-12);
  EXPECT_GT(maxErrorInWindow(meas, ref, 0.0, 1.0), 4.0);
  EXPECT_LT(maxErrorInWindow(meas, ref, 2.0, 3.0), 0.0);  // nothing in the window
}

}  // namespace
}  // namespace quad_bringup
