// B-splines and transfer trajectories (thesis section 6.5): basis properties, derivatives against
// finite differences, boundary interpolation, continuity across interior knots, time scaling.
#include <gtest/gtest.h>

#include "quad_grasp_planner/bspline.h"
#include "quad_grasp_planner/transfer.h"
#include "test_utils.h"

namespace quad_grasp_planner {
namespace {

BSpline randomSpline(testing::Random& rng, int degree, int n, double t0, double t1) {
  Eigen::MatrixXd ctrl(n, 3);
  for (int i = 0; i < n; ++i) ctrl.row(i) = rng.vector(2.0).transpose();
  return BSpline(degree, BSpline::clampedUniformKnots(degree, n, t0, t1), ctrl);
}

class BSplineTest : public ::testing::TestWithParam<unsigned> {};

TEST_P(BSplineTest, BasisIsAPartitionOfUnityAndNonNegative) {
  testing::Random rng(GetParam());
  for (int degree : {2, 3, 4}) {
    const BSpline s = randomSpline(rng, degree, 8, 0.0, rng.uniform(0.5, 3.0));
    for (int i = 0; i <= 50; ++i) {
      const double t = s.startTime() + (s.endTime() - s.startTime()) * i / 50.0;
      const Eigen::MatrixXd d = s.basisDerivatives(t, degree, nullptr);
      EXPECT_NEAR(d.row(0).sum(), 1.0, 1e-12);
      EXPECT_GE(d.row(0).minCoeff(), -1e-15);
      for (int k = 1; k <= degree; ++k) EXPECT_NEAR(d.row(k).sum(), 0.0, 1e-8);
    }
  }
}

TEST_P(BSplineTest, DerivativesMatchFiniteDifferences) {
  testing::Random rng(GetParam());
  const BSpline s = randomSpline(rng, 4, 8, 0.0, 2.0);
  const double h = 1e-6;
  for (double t : {0.1, 0.3, 0.77, 1.2, 1.9}) {  // away from the knots 0.5, 1, 1.5
    const Eigen::MatrixXd d = s.evaluate(t, 4);
    for (int k = 0; k < 4; ++k) {
      const Eigen::RowVectorXd fd = (s.evaluate(t + h, k).row(k) - s.evaluate(t - h, k).row(k)) / (2 * h);
      EXPECT_LT((fd - d.row(k + 1)).norm(), 1e-5 * (1.0 + d.row(k + 1).norm())) << "order " << k + 1;
    }
  }
}

TEST_P(BSplineTest, DegreeFourIsC3AcrossInteriorKnots) {
  testing::Random rng(GetParam());
  const BSpline s = randomSpline(rng, 4, 8, 0.0, 2.0);
  const double eps = 1e-9;
  for (double knot : {0.5, 1.0, 1.5}) {
    const Eigen::MatrixXd left = s.evaluate(knot - eps, 3), right = s.evaluate(knot + eps, 3);
    for (int k = 0; k <= 3; ++k) {
      EXPECT_LT((left.row(k) - right.row(k)).norm(), 1e-6 * (1.0 + left.row(k).norm()))
          << "order " << k << " at knot " << knot;
    }
  }
}

TEST_P(BSplineTest, InterpolatesBoundaryDerivativesAndScalesInTime) {
  testing::Random rng(GetParam());
  Eigen::MatrixXd start(4, 3), end(4, 3);
  for (int i = 0; i < 4; ++i) {
    start.row(i) = rng.vector(2.0).transpose();
    end.row(i) = rng.vector(2.0).transpose();
  }
  BSpline s;
  std::string why;
  ASSERT_TRUE(BSpline::interpolateBoundary(4, 0.0, 3.0, start, end, &s, &why)) << why;
  EXPECT_LT((s.evaluate(0.0, 3) - start).norm(), 1e-9);
  EXPECT_LT((s.evaluate(3.0, 3) - end).norm(), 1e-9);
  // Property 6: the spline on scaled knots with the same control points has derivatives / lambda^k.
  const double lambda = 1.7;
  const BSpline scaled(4, s.knots() * lambda, s.controlPoints());
  const Eigen::MatrixXd a = s.evaluate(1.1, 4), b = scaled.evaluate(1.1 * lambda, 4);
  for (int k = 0; k <= 4; ++k) {
    EXPECT_LT((b.row(k) * std::pow(lambda, k) - a.row(k)).norm(), 1e-9 * (1.0 + a.row(k).norm()));
  }
}

// Boundary conditions with every derivative drawn from [-scale, scale] times 5, 2, 3, 5 (position to
// jerk), yaw in [-3, 3] rad and yaw rate in [-1, 1] rad/s.
FlatBoundary randomBoundary(testing::Random& rng, double scale) {
  FlatBoundary b;
  b.position = rng.vector(5.0 * scale);
  b.velocity = rng.vector(2.0 * scale);
  b.acceleration = rng.vector(3.0 * scale);
  b.jerk = rng.vector(5.0 * scale);
  b.yaw = rng.uniform(-3, 3);
  b.yaw_rate = rng.uniform(-1, 1);
  return b;
}

TEST_P(BSplineTest, TransferInterpolatesAllFlatBoundaryConditions) {
  testing::Random rng(GetParam());
  const FlatBoundary a = randomBoundary(rng, 1.0), b = randomBoundary(rng, 1.0);
  TransferTrajectory tr;
  const double T = rng.uniform(0.5, 6.0);
  std::string why;
  ASSERT_TRUE(tr.create(a, b, T, &why)) << why;
  for (const auto& [t, bc] : {std::pair<double, FlatBoundary>{0.0, a}, {T, b}}) {
    const FlatOutput f = tr.evaluate(t);
    EXPECT_LT((f.position - bc.position).norm(), 1e-9);
    EXPECT_LT((f.velocity - bc.velocity).norm(), 1e-9);
    EXPECT_LT((f.acceleration - bc.acceleration).norm(), 1e-9);
    EXPECT_LT((f.jerk - bc.jerk).norm(), 1e-9);
    EXPECT_NEAR(f.yaw, bc.yaw, 1e-9);
    EXPECT_NEAR(f.yaw_rate, bc.yaw_rate, 1e-9);
  }
  // Yaw is C^1 at its interior knot, position C^3 at its interior knots.
  const double eps = 1e-9;
  const FlatOutput l = tr.evaluate(T / 2 - eps), r = tr.evaluate(T / 2 + eps);
  EXPECT_NEAR(l.yaw_rate, r.yaw_rate, 1e-6);
  EXPECT_LT((l.jerk - r.jerk).norm(), 1e-5);
}

TEST_P(BSplineTest, NormalisedTransferEqualsTheDirectInterpolationInTime) {
  // The transfer solves its systems once in s = t / T; the general solver on knots in t must agree.
  testing::Random rng(GetParam());
  FlatBoundary a, b;
  a.position = rng.vector(3.0);
  a.velocity = rng.vector(1.0);
  a.acceleration = rng.vector(2.0);
  a.jerk = rng.vector(3.0);
  b.position = rng.vector(3.0);
  b.jerk = rng.vector(3.0);
  const double T = rng.uniform(0.5, 5.0);
  TransferTrajectory tr;
  ASSERT_TRUE(tr.create(a, b, T));
  Eigen::MatrixXd start(4, 3), end(4, 3);
  start << a.position.transpose(), a.velocity.transpose(), a.acceleration.transpose(), a.jerk.transpose();
  end << b.position.transpose(), b.velocity.transpose(), b.acceleration.transpose(), b.jerk.transpose();
  BSpline direct;
  std::string why;
  ASSERT_TRUE(BSpline::interpolateBoundary(4, 0.0, T, start, end, &direct, &why)) << why;
  EXPECT_LT((tr.positionSpline().controlPoints() - direct.controlPoints()).norm(), 1e-9);
  for (double t : {0.0, 0.3 * T, 0.71 * T, T}) {
    const FlatOutput f = tr.evaluate(t);
    const Eigen::MatrixXd d = direct.evaluate(t, 4);
    EXPECT_LT((f.snap - d.row(4).transpose()).norm(), 1e-7 * (1.0 + f.snap.norm())) << "t = " << t;
    EXPECT_LT((f.velocity - d.row(1).transpose()).norm(), 1e-9) << "t = " << t;
  }
}

TEST_P(BSplineTest, TransferTaylorSpansEqualTheBasisRecursion) {
  // evaluate() uses per-span Taylor coefficients; the Cox-de Boor recursion on the same control
  // points must give every derivative, on both sides of each interior knot.
  testing::Random rng(GetParam());
  const FlatBoundary a = randomBoundary(rng, 0.6), b = randomBoundary(rng, 0.6);
  const double T = rng.uniform(0.5, 5.0);
  TransferTrajectory tr;
  ASSERT_TRUE(tr.create(a, b, T));
  const BSpline spline = tr.positionSpline();
  std::vector<double> times = {0.0, T};  // and points off the knots (at a knot snap takes either side)
  for (int i = 0; i < 40; ++i) times.push_back(T * (i + 0.37) / 40.0);
  for (double knot : tr.interiorKnotTimes()) {
    times.push_back(knot - 1e-9 * T);
    times.push_back(knot + 1e-9 * T);
  }
  for (double t : times) {
    const FlatOutput f = tr.evaluate(t);
    const Eigen::MatrixXd d = spline.evaluate(t, 4);
    const Eigen::Vector3d ours[] = {f.position, f.velocity, f.acceleration, f.jerk, f.snap};
    for (int k = 0; k <= 4; ++k) {
      EXPECT_LT((ours[k] - d.row(k).transpose()).norm(), 1e-8 * (1.0 + ours[k].norm()))
          << "order " << k << " at t = " << t;
    }
    // Yaw: rate and acceleration are the derivatives of yaw and rate (central differences away
    // from the yaw knot at T / 2, where the acceleration jumps).
    const double h = 1e-5 * T;
    if (t > h && t < T - h && std::abs(t - 0.5 * T) > 2 * h) {
      const FlatOutput l = tr.evaluate(t - h), r = tr.evaluate(t + h);
      EXPECT_NEAR(f.yaw_rate, (r.yaw - l.yaw) / (2 * h), 1e-6 * (1.0 + std::abs(f.yaw_rate)));
      EXPECT_NEAR(f.yaw_acceleration, (r.yaw_rate - l.yaw_rate) / (2 * h),
                  1e-5 * (1.0 + std::abs(f.yaw_acceleration)));
    }
  }
}

TEST(Transfer, RejectsBadInput) {
  TransferTrajectory tr;
  FlatBoundary a, b;
  std::string why;
  EXPECT_FALSE(tr.create(a, b, 0.0, &why));
  EXPECT_FALSE(tr.create(a, b, -1.0, &why));
  b.velocity.x() = std::nan("");
  EXPECT_FALSE(tr.create(a, b, 1.0, &why));
  EXPECT_NE(why.find("non-finite"), std::string::npos) << why;
}

INSTANTIATE_TEST_SUITE_P(Seeds, BSplineTest, ::testing::ValuesIn(testing::seeds()));

}  // namespace
}  // namespace quad_grasp_planner
