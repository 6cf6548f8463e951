// The target estimator: convergence and consistency on a constant-velocity target, tracking of a
// velocity change, and the gate (non-finite poses, jumps, stale stamps, a lost target found again).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "quad_se3_controller/target_estimator.h"

namespace quad_se3_controller {
namespace {

constexpr double kPeriod = 0.005;  // motion capture at 200 Hz

TEST(TargetEstimator, ConvergesOnAConstantVelocityTargetAndItsVarianceMatchesItsError) {
  TargetEstimatorParams params;
  const Eigen::Vector3d r0(0, -3.5, 0.478), v(0.3, 1.0, 0.0);
  double nees = 0.0;  // normalised estimation error squared of the velocity, over runs and axes
  int count = 0;
  for (unsigned seed = 0; seed < 50; ++seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> noise(0.0, params.position_noise);
    TargetEstimator estimator(params);
    for (int k = 0; k <= 400; ++k) {  // 2 s
      const double t = k * kPeriod;
      ASSERT_EQ(estimator.update(t, r0 + v * t + Eigen::Vector3d(noise(rng), noise(rng), noise(rng))), "");
    }
    const TargetEstimate& e = estimator.estimate();
    EXPECT_LT((e.velocity - v).norm(), 0.02) << "seed " << seed;  // 3.4 mm/s per axis, 1 sigma
    EXPECT_LT((e.position - (r0 + v * 2.0)).norm(), 0.003) << "seed " << seed;
    for (int i = 0; i < 3; ++i) {
      nees += std::pow(e.velocity(i) - v(i), 2) / e.velocity_variance(i);
      ++count;
    }
  }
  // A consistent filter's NEES averages 1; white acceleration noise on a target that has none makes it
  // cautious (below 1), never overconfident.
  EXPECT_GT(nees / count, 0.05);
  EXPECT_LT(nees / count, 1.5);
}

TEST(TargetEstimator, FollowsAVelocityChangeWithinAFewTenthsOfASecond) {
  TargetEstimatorParams params;
  TargetEstimator estimator(params);
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, params.position_noise);
  // 1 m/s along y, then 1.3 m/s over a 0.2 s ramp from t = 1 s (the speed-up scenario).
  Eigen::Vector3d r(0, -3.5, 0.478), v(0, 1, 0);
  double worst_after = 0.0;
  for (int k = 0; k <= 500; ++k) {
    const double t = k * kPeriod;
    if (k > 0) {
      const double a = t > 1.0 && t <= 1.2 + 1e-9 ? 1.5 : 0.0;
      r += v * kPeriod + Eigen::Vector3d(0, 0.5 * a * kPeriod * kPeriod, 0);
      v.y() += a * kPeriod;
    }
    ASSERT_EQ(estimator.update(t, r + Eigen::Vector3d(noise(rng), noise(rng), noise(rng))), "");
    if (t >= 1.8) worst_after = std::max(worst_after, (estimator.estimate().velocity - v).norm());
  }
  EXPECT_NEAR(v.y(), 1.3, 1e-9);
  EXPECT_LT(worst_after, 0.02);
}

TEST(TargetEstimator, RejectsNonFinitePosesJumpsAndStaleStampsAndFindsALostTargetAgain) {
  TargetEstimatorParams params;
  TargetEstimator estimator(params);
  for (int k = 0; k <= 100; ++k) ASSERT_EQ(estimator.update(k * kPeriod, Eigen::Vector3d(0, k * kPeriod, 0.5)), "");
  const TargetEstimate before = estimator.estimate();
  const double t = 100 * kPeriod;
  EXPECT_NE(estimator.update(t + kPeriod, Eigen::Vector3d(std::nan(""), 0, 0)).find("non-finite"), std::string::npos);
  const std::string jump = estimator.update(t + kPeriod, Eigen::Vector3d(3, 0.5, 0.5));  // 3 m off
  EXPECT_NE(jump.find("from the prediction"), std::string::npos) << jump;
  EXPECT_NE(estimator.update(t, Eigen::Vector3d(0, 0.5, 0.5)).find("not after"), std::string::npos);
  EXPECT_EQ(estimator.estimate().position, before.position);  // nothing rejected reached the estimate
  EXPECT_EQ(estimator.estimate().velocity, before.velocity);
  EXPECT_EQ(estimator.rejected(), 3);
  EXPECT_TRUE(estimator.fresh(t + 0.1));
  EXPECT_FALSE(estimator.fresh(t + 0.25));  // not seen for more than 0.2 s: lost
  // Seen again after the timeout (elsewhere): a new track, its velocity not yet known.
  EXPECT_EQ(estimator.update(t + 0.5, Eigen::Vector3d(3, 0, 0.5)), "");
  EXPECT_EQ(estimator.estimate().track, before.track + 1);
  EXPECT_EQ(estimator.estimate().velocity, Eigen::Vector3d::Zero());
  EXPECT_GT(estimator.estimate().velocity_variance.minCoeff(), 1.0);
  TargetEstimatorParams bad;
  bad.timeout = 0.0;
  EXPECT_NE(bad.validate().find("timeout"), std::string::npos);
}

}  // namespace
}  // namespace quad_se3_controller
