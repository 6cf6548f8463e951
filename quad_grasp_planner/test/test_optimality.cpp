// The optimality reference (benchmark/min_time_ocp.h): its derivatives against finite differences, a
// problem with a closed-form answer, and the physics of a real transfer.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "min_time_ocp.h"
#include "shape_hessian.h"
#include "shape_test_problem.h"
#include "quad_grasp_planner/flat_map.h"
#include "quad_grasp_planner/grasp_planner.h"
#include "test_utils.h"

namespace quad_grasp_planner {
namespace optimality {
namespace {

Eigen::VectorXd someState(bool lag) {
  Eigen::VectorXd x(lag ? 17 : 13);
  const Eigen::Quaterniond q = Eigen::Quaterniond(Eigen::AngleAxisd(0.4, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()));
  x << 0.3, -1.2, 2.5, 0.7, -0.4, 1.1, q.w(), q.x(), q.y(), q.z(), 0.9, -1.3, 0.4, Eigen::Vector4d(3, 1, 2.5, 4.2)
                                                                                  .head(lag ? 4 : 0);
  return x;
}

class ShootingJacobian : public ::testing::TestWithParam<bool> {};

TEST_P(ShootingJacobian, MatchesCentralDifferences) {
  const VehicleParams vehicle;
  const bool lag = GetParam();
  const double tau = lag ? 0.02 : 0.0;
  const Eigen::VectorXd x = someState(lag);
  const Eigen::Vector4d u(2.0, 3.5, 1.2, 4.0);
  const double T = 0.8;
  const int N = 10, substeps = 2;
  Eigen::MatrixXd J;
  const Eigen::VectorXd next = shootInterval(vehicle, tau, x, u, T, N, substeps, &J);
  EXPECT_TRUE(next.isApprox(shootInterval(vehicle, tau, x, u, T, N, substeps, nullptr), 1e-14));
  const int nx = x.size();
  ASSERT_EQ(J.rows(), nx);
  ASSERT_EQ(J.cols(), nx + 5);
  const double h = 1e-6;
  for (int c = 0; c < nx + 5; ++c) {
    Eigen::VectorXd xp = x, xm = x;
    Eigen::Vector4d up = u, um = u;
    double Tp = T, Tm = T;
    if (c < nx) xp[c] += h, xm[c] -= h;
    else if (c < nx + 4) up[c - nx] += h, um[c - nx] -= h;
    else Tp += h, Tm -= h;
    const Eigen::VectorXd fd = (shootInterval(vehicle, tau, xp, up, Tp, N, substeps, nullptr) -
                                shootInterval(vehicle, tau, xm, um, Tm, N, substeps, nullptr)) / (2 * h);
    EXPECT_LT((fd - J.col(c)).lpNorm<Eigen::Infinity>(), 1e-6 * std::max(1.0, fd.lpNorm<Eigen::Infinity>()))
        << "column " << c;
  }
}

INSTANTIATE_TEST_SUITE_P(WithAndWithoutMotorLag, ShootingJacobian, ::testing::Values(false, true));

// A vertical rest-to-rest climb of h: full thrust, then none (bang-bang). With a+ = 4 F_max / m - g and
// a- = g - 4 F_min / m, the switch comes at t1 = sqrt(2 h a- / (a+ (a+ + a-))) and T = t1 (1 + a+ / a-).
TEST(MinTimeReference, VerticalRestToRestIsTheClosedFormBangBang) {
  const VehicleParams vehicle;
  const double h = 2.0;
  const double a_up = 4 * vehicle.max_rotor_force / vehicle.mass - vehicle.gravity;
  const double a_down = vehicle.gravity - 4 * vehicle.min_rotor_force / vehicle.mass;
  const double t1 = std::sqrt(2 * h * a_down / (a_up * (a_up + a_down)));
  const double T_exact = t1 * (1 + a_up / a_down);

  BodyState start, end;
  end.position.z() = h;
  OcpOptions options;
  options.intervals = 60;
  OcpGuess guess;
  guess.duration = 2.0;
  const double hover = vehicle.mass * vehicle.gravity / 4;
  for (int k = 0; k <= options.intervals; ++k) {
    BodyState b;
    b.position.z() = h * k / options.intervals;
    guess.nodes.push_back(b);
    if (k < options.intervals) guess.inputs.push_back(Eigen::Vector4d::Constant(hover));
  }
  const OcpSolution s = solveMinTime(vehicle, start, end, guess, options);
  ASSERT_TRUE(s.converged) << s.status;
  EXPECT_TRUE(s.verified()) << s.end_position_error << " m, " << s.end_attitude_error << " rad";
  // Equal intervals put the switch inside one of them: the discrete optimum is a hair longer.
  EXPECT_GE(s.duration, T_exact - 1e-6);
  EXPECT_LT(s.duration, 1.01 * T_exact) << "closed form " << T_exact << " s";
  EXPECT_NEAR(s.inputs.front().minCoeff(), vehicle.max_rotor_force, 1e-3);
  EXPECT_NEAR(s.inputs.back().maxCoeff(), vehicle.min_rotor_force, 1e-3);
  EXPECT_LT(s.max_tilt, 1e-3) << "a vertical climb stays level";
}

// Our planned transfer is feasible for the same vehicle, so the minimum time is never longer, and
// every rotor force of the answer lies within the limits.
TEST(MinTimeReference, APlannedTransferIsNeverFasterThanTheReference) {
  const VehicleParams vehicle;
  GraspPlanner planner(vehicle);
  const PlanRequest req = testing::thesisRequest(0.0, "fixed");
  const PlanResult plan = planner.plan(req);
  ASSERT_TRUE(plan.success) << plan.message;
  OcpOptions options;
  options.intervals = 30;
  OcpGuess guess;
  guess.duration = plan.approach.duration();
  for (int k = 0; k <= options.intervals; ++k) {
    VehicleState v;
    ASSERT_EQ(flatToState(vehicle, plan.approach.evaluate(k * guess.duration / options.intervals), &v),
              FlatMapStatus::kOk);
    BodyState b;
    b.position = v.position;
    b.velocity = v.velocity;
    b.attitude = Eigen::Quaterniond(v.R_W_B);
    if (k > 0 && b.attitude.coeffs().dot(guess.nodes.back().attitude.coeffs()) < 0) b.attitude.coeffs() *= -1;
    b.omega_B = v.omega_B;
    guess.nodes.push_back(b);
    if (k < options.intervals) guess.inputs.push_back(v.rotor_forces);
  }
  const OcpSolution s = solveMinTime(vehicle, guess.nodes.front(), guess.nodes.back(), guess, options);
  ASSERT_TRUE(s.converged) << s.status;
  EXPECT_TRUE(s.verified()) << s.end_position_error << " m, " << s.end_attitude_error << " rad";
  EXPECT_LE(s.duration, plan.approach.duration() + 1e-6);
  EXPECT_GE(s.min_force, vehicle.min_rotor_force - 1e-6);
  EXPECT_LE(s.max_force, vehicle.max_rotor_force + 1e-6);
  EXPECT_LE(s.max_tilt, options.max_tilt + 0.05) << "tilt is bounded at the nodes; between them a little more";
}

// OcpOptions::rate_margin: the answer keeps r (w_x^2 + w_y^2) of room at every interior node, for both
// inputs next to it, and is no faster than the answer without that room (with the exact Hessian as with
// the quasi-Newton one: the rows' curvature is in eval_h).
TEST(MinTimeReference, ARateMarginKeepsItsRoomAndCostsTime) {
  const VehicleParams vehicle;
  GraspPlanner planner(vehicle);
  const PlanResult plan = planner.plan(testing::thesisRequest(0.0, "fixed"));
  ASSERT_TRUE(plan.success) << plan.message;
  OcpOptions options;
  options.intervals = 30;
  const OcpGuess guess = guessFrom(vehicle, plan.approach, options.intervals);
  const OcpSolution free = solveMinTime(vehicle, guess.nodes.front(), guess.nodes.back(), guess, options);
  ASSERT_TRUE(free.verified()) << free.status;
  double fastest = 0.0;  // the free answer's largest roll and pitch rate
  for (const BodyState& b : free.nodes) fastest = std::max(fastest, b.omega_B.head<2>().norm());
  ASSERT_GT(fastest, 3.0) << "a minimum-time transfer turns fast";
  double quasi_newton = 0.0;
  for (const bool exact : {false, true}) {
    OcpOptions rated = options;
    rated.rate_margin = 0.15;
    rated.exact_hessian = exact;
    const OcpSolution s = solveMinTime(vehicle, guess.nodes.front(), guess.nodes.back(), guess, rated);
    ASSERT_TRUE(s.verified()) << s.status << (exact ? " (exact Hessian)" : "");
    EXPECT_GT(s.duration, free.duration + 0.01) << "the room at " << fastest << " rad/s is not free";
    EXPECT_LE(s.duration, plan.approach.duration() + 1e-6);
    if (exact) EXPECT_NEAR(s.duration, quasi_newton, 1e-3 * quasi_newton) << "the same optimum either way";
    quasi_newton = s.duration;
    for (int k = 1; k < options.intervals; ++k) {
      const double room = rated.rate_margin * s.nodes[k].omega_B.head<2>().squaredNorm();
      for (int a = k - 1; a <= k; ++a) {
        EXPECT_GE(s.inputs[a].minCoeff(), vehicle.min_rotor_force + room - 1e-6) << "node " << k;
        EXPECT_LE(s.inputs[a].maxCoeff(), vehicle.max_rotor_force - room + 1e-6) << "node " << k;
      }
    }
  }
}

// The shaping's Lagrangian Hessian (benchmark/shape_hessian.h, spline_space_benchmark --exact-hessian)
// against central differences of the constraint Jacobian's J' lambda, multipliers on every seventh row.
TEST(ShapeHessian, MatchesCentralDifferencesOfTheConstraintJacobian) {
  testing::ShapeTestProblem p(7);
  ASSERT_TRUE(p.valid);
  const int n = p.n, m = p.rows();
  std::vector<double> lambda(m, 0.0);
  for (int r = 0; r < m; r += 7) lambda[r] = p.rng.uniform(0.0, 0.1);
  Eigen::MatrixXd H;
  benchmark::lagrangianHessian(&p.constraints, p.z.data(), lambda.data(), &H);
  ASSERT_EQ(H.rows(), n);
  const Eigen::Map<const Eigen::VectorXd> lam(lambda.data(), m);
  std::vector<double> values(m), jp(static_cast<size_t>(m) * n), jm(jp.size());
  using Jacobian = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>;
  double worst = 0.0, scale = 0.0;
  for (int j = 0; j < n; ++j) {
    const auto [zp, zm] = p.around(j, 1e-4);
    p.constraints.constraints(zp.data(), values.data(), jp.data());
    p.constraints.constraints(zm.data(), values.data(), jm.data());
    const Eigen::VectorXd fd =
        (Jacobian(jp.data(), m, n).transpose() * lam - Jacobian(jm.data(), m, n).transpose() * lam) / (2 * p.step(j, 1e-4));
    worst = std::max(worst, (fd - H.col(j)).cwiseAbs().maxCoeff());
    scale = std::max(scale, fd.cwiseAbs().maxCoeff());
  }
  EXPECT_GT(scale, 1.0) << "the constraints curve";
  EXPECT_LT(worst, 1e-3 * scale) << "largest second derivative " << scale;
  EXPECT_LT((H - H.transpose()).cwiseAbs().maxCoeff(), 1e-9 * scale);
}

}  // namespace
}  // namespace optimality
}  // namespace quad_grasp_planner
