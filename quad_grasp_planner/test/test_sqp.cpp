// The shaping's own SQP (sqp.h): the dual active-set QP meets its KKT conditions whether it starts from
// every row, from a few candidates or from a hinted active set, and reports inconsistent constraints;
// the SQP finds known optima of smooth problems with one and with hundreds of constraints.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "sqp.h"
#include "test_utils.h"

namespace quad_grasp_planner {
namespace {

using detail::DualQpResult;
using detail::solveDualQp;
using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct RandomQp {
  Eigen::MatrixXd G;
  Eigen::VectorXd a, b;
  RowMatrix C;
};

// A definite G, and m constraints that a random point satisfies with room (so the QP is feasible).
RandomQp randomQp(testing::Random& rng, int n, int m) {
  RandomQp q;
  Eigen::MatrixXd A(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) A(i, j) = rng.uniform(-1.0, 1.0);
  }
  q.G = A * A.transpose() + 0.1 * Eigen::MatrixXd::Identity(n, n);
  q.a.resize(n);
  for (int i = 0; i < n; ++i) q.a[i] = rng.uniform(-5.0, 5.0);
  Eigen::VectorXd inside(n);
  for (int i = 0; i < n; ++i) inside[i] = rng.uniform(-1.0, 1.0);
  q.C.resize(m, n);
  q.b.resize(m);
  for (int r = 0; r < m; ++r) {
    for (int j = 0; j < n; ++j) q.C(r, j) = rng.uniform(-1.0, 1.0);
    q.b[r] = q.C.row(r).dot(inside) - rng.uniform(0.0, 1.0);
  }
  return q;
}

// Primal feasibility, dual feasibility, stationarity and complementary slackness.
void expectKkt(const RandomQp& q, const Eigen::VectorXd& x, const Eigen::VectorXd& lambda) {
  const Eigen::VectorXd slack = q.C * x - q.b;
  EXPECT_GE(slack.minCoeff(), -1e-9);
  EXPECT_GE(lambda.minCoeff(), 0.0);
  EXPECT_LT((q.G * x + q.a - q.C.transpose() * lambda).norm(), 1e-8);
  EXPECT_LT(lambda.cwiseProduct(slack).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(DualQp, MeetsTheKktConditionsFromEveryRowFromCandidatesAndFromAHint) {
  testing::Random rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    const RandomQp q = randomQp(rng, 8, 60);
    Eigen::VectorXd x, lambda;
    const DualQpResult all = solveDualQp(q.G, q.a, q.C, q.b, {}, &x, &lambda);
    ASSERT_TRUE(all.solved) << "trial " << trial;
    expectKkt(q, x, lambda);
    ASSERT_FALSE(all.active.empty()) << "the unconstrained minimum is outside: some constraint binds";
    // From five candidates only: the rows left out are checked before the answer, which is the same.
    Eigen::VectorXd x_screened, lambda_screened;
    const DualQpResult screened = solveDualQp(q.G, q.a, q.C, q.b, {0, 1, 2, 3, 4}, &x_screened, &lambda_screened);
    ASSERT_TRUE(screened.solved);
    expectKkt(q, x_screened, lambda_screened);
    EXPECT_LT((x_screened - x).norm(), 1e-8);
    EXPECT_GE(screened.full_checks, 1);
    // Warm, from the answer's own active set (and from a wrong one: two rows that are not active).
    for (const std::vector<int>& hint : {all.active, std::vector<int>{all.active.front(), 7, 13}}) {
      Eigen::VectorXd x_warm, lambda_warm;
      const DualQpResult warm = solveDualQp(q.G, q.a, q.C, q.b, {}, &x_warm, &lambda_warm, hint);
      ASSERT_TRUE(warm.solved);
      expectKkt(q, x_warm, lambda_warm);
      EXPECT_LT((x_warm - x).norm(), 1e-8);
    }
    Eigen::VectorXd x_hot, lambda_hot;
    EXPECT_EQ(solveDualQp(q.G, q.a, q.C, q.b, {}, &x_hot, &lambda_hot, all.active).iterations, 0)
        << "started at its answer, nothing to add or drop";
  }
}

// The second-order correction's re-solve: the same G and C with another b, from the factors the first
// solve left (its active set, J and R), meets the KKT conditions of the new QP and finds what a solve
// from scratch finds; sparse rows (most entries zero, as the shaping's) are read correctly.
TEST(DualQp, ReSolvesAnotherRightHandSideFromTheFactorsItLeft) {
  testing::Random rng(12);
  for (int trial = 0; trial < 20; ++trial) {
    RandomQp q = randomQp(rng, 12, 80);
    for (int r = 0; r < q.C.rows(); ++r) {
      for (int j = 0; j < q.C.cols(); ++j) {
        if (j != 0 && std::abs(j - r % 12) > 2) q.C(r, j) = 0.0;  // a band and the first column
      }
      q.b[r] = -rng.uniform(0.0, 1.0);  // x = 0 inside
    }
    Eigen::VectorXd x, lambda;
    detail::DualQpFactors factors;
    ASSERT_TRUE(solveDualQp(q.G, q.a, q.C, q.b, {}, &x, &lambda, {}, &factors).solved);
    expectKkt(q, x, lambda);
    ASSERT_TRUE(factors.valid);
    ASSERT_FALSE(factors.active.empty()) << "some constraint binds";
    for (int r = 0; r < q.b.size(); ++r) q.b[r] = std::min(q.b[r] + rng.uniform(-0.2, 0.2), -0.01);
    Eigen::VectorXd x_again, lambda_again, x_fresh, lambda_fresh;
    ASSERT_TRUE(solveDualQp(q.G, q.a, q.C, q.b, {}, &x_again, &lambda_again, {}, &factors).solved) << "trial " << trial;
    expectKkt(q, x_again, lambda_again);
    ASSERT_TRUE(solveDualQp(q.G, q.a, q.C, q.b, {}, &x_fresh, &lambda_fresh).solved);
    EXPECT_LT((x_again - x_fresh).norm(), 1e-8);
  }
}

TEST(DualQp, ReportsInconsistentConstraints) {
  const Eigen::MatrixXd G = Eigen::MatrixXd::Identity(2, 2);
  const Eigen::VectorXd a = Eigen::VectorXd::Zero(2);
  RowMatrix C(2, 2);
  C << 1.0, 0.0, -1.0, 0.0;  // x >= 1 and -x >= 0
  const Eigen::VectorXd b = Eigen::Vector2d(1.0, 0.0);
  Eigen::VectorXd x, lambda;
  EXPECT_FALSE(solveDualQp(G, a, C, b, {}, &x, &lambda).solved);
  EXPECT_TRUE(x.allFinite());
}

TEST(Sqp, FindsTheMinimumOfALinearObjectiveOnADisc) {
  // min -(x + y) s.t. x^2 + y^2 <= 1: (1, 1) / sqrt(2), from outside the disc and from inside.
  const auto disc = [](const double* z, double* c, double* jacobian) {
    c[0] = z[0] * z[0] + z[1] * z[1] - 1.0;
    if (jacobian != nullptr) {
      jacobian[0] = 2.0 * z[0];
      jacobian[1] = 2.0 * z[1];
    }
  };
  for (const std::vector<double>& start : {std::vector<double>{3.0, -2.0}, std::vector<double>{0.1, 0.2}}) {
    const detail::SqpResult r = detail::minimiseLinearSqp({-1.0, -1.0}, 1, disc, {-10.0, -10.0}, {10.0, 10.0}, start,
                                                          detail::SqpOptions());
    ASSERT_TRUE(r.feasible) << r.status;
    EXPECT_NEAR(r.z[0], M_SQRT1_2, 1e-5) << r.status;
    EXPECT_NEAR(r.z[1], M_SQRT1_2, 1e-5) << r.status;
  }
}

TEST(Sqp, FindsTheSmallestCircleAroundHundredsOfPoints) {
  // min r s.t. |p_i - c|^2 - r^2 <= 0 for 400 points: 40 of them on the circle of radius 2 about (1, -0.5)
  // and the rest inside it, so that is the answer; one row per point, and three variables (r, c).
  testing::Random rng(3);
  std::vector<Eigen::Vector2d> points;
  const Eigen::Vector2d centre(1.0, -0.5);
  for (int i = 0; i < 40; ++i) {
    const double angle = 2.0 * M_PI * i / 40.0;
    points.push_back(centre + 2.0 * Eigen::Vector2d(std::cos(angle), std::sin(angle)));
  }
  while (points.size() < 400) {
    const Eigen::Vector2d p = centre + Eigen::Vector2d(rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0));
    if ((p - centre).norm() < 1.99) points.push_back(p);
  }
  const int m = static_cast<int>(points.size());
  const auto rows = [&](const double* z, double* c, double* jacobian) {
    const Eigen::Vector2d at(z[1], z[2]);
    for (int i = 0; i < m; ++i) {
      const Eigen::Vector2d d = points[static_cast<size_t>(i)] - at;
      c[i] = d.squaredNorm() - z[0] * z[0];
      if (jacobian == nullptr) continue;
      jacobian[3 * i] = -2.0 * z[0];
      jacobian[3 * i + 1] = -2.0 * d.x();
      jacobian[3 * i + 2] = -2.0 * d.y();
    }
  };
  detail::SqpOptions options;
  options.trust_radius = 1.0;
  const detail::SqpResult r =
      detail::minimiseLinearSqp({1.0, 0.0, 0.0}, m, rows, {0.0, -10.0, -10.0}, {20.0, 10.0, 10.0}, {5.0, 0.0, 0.0}, options);
  ASSERT_TRUE(r.feasible) << r.status;
  EXPECT_NEAR(r.z[0], 2.0, 1e-5) << r.status;
  EXPECT_NEAR(r.z[1], centre.x(), 1e-4);
  EXPECT_NEAR(r.z[2], centre.y(), 1e-4);
  std::vector<double> c(static_cast<size_t>(m));
  rows(r.z.data(), c.data(), nullptr);
  EXPECT_LE(*std::max_element(c.begin(), c.end()), options.feasibility);
}

}  // namespace
}  // namespace quad_grasp_planner
