// Gripper-closure trajectories (thesis 6.1-6.3): the gripper centre stays on the moving target with
// the target's velocity, the flat map reproduces the rigid rotation, and the force balances hold.
#include <gtest/gtest.h>

#include "quad_grasp_planner/closure.h"
#include "quad_grasp_planner/geometry.h"
#include "test_utils.h"

namespace quad_grasp_planner {
namespace {

struct ClosureCase {
  ClosureTrajectory closure;
  Eigen::Vector3d target_velocity;
};

// A random admissible closure of the given class (seeded).
ClosureCase randomClosure(testing::Random& rng, ClosureClass cls, const VehicleParams& v) {
  ClosureParams p;
  p.closure_class = cls;
  p.zeta = rng.uniform(-M_PI, M_PI);
  p.direction = rng.uniform(0, 1) < 0.5 ? -1 : 1;
  if (cls == ClosureClass::kHorizontal) {
    double lo = 0, hi = 0;
    horizontalXiInterval(v.gripper_zenith, &lo, &hi);
    p.xi = rng.uniform(lo + 0.05, hi);
    p.duration = rng.uniform(0.1, 1.5);
  } else {
    do {
      p.xi = rng.uniform(0.0, 1.2);
      p.xi_rate = rng.uniform(-2.0, 2.0);
      p.duration = std::min(0.6, 0.9 * ClosureTrajectory::verticalThrustDuration(v, p.xi, p.xi_rate, 2.0));
    } while (p.duration < 0.05);
  }
  ClosureCase c;
  c.target_velocity = rng.vector(1.5);
  const std::string why = c.closure.create(v, p, rng.vector(3.0), c.target_velocity);
  EXPECT_EQ(why, "") << "xi " << p.xi << " xi_rate " << p.xi_rate << " T " << p.duration;
  return c;
}

struct ClassAndSeed {
  ClosureClass cls;
  unsigned seed;
};

class ClosureTest : public ::testing::TestWithParam<std::tuple<ClosureClass, unsigned>> {
 protected:
  void SetUp() override {
    rng_ = std::make_unique<testing::Random>(std::get<1>(GetParam()));
    c_ = randomClosure(*rng_, std::get<0>(GetParam()), vehicle_);
  }
  VehicleParams vehicle_;
  std::unique_ptr<testing::Random> rng_;
  ClosureCase c_;
};

TEST_P(ClosureTest, GripperCentreStaysOnTheMovingTargetWithItsVelocity) {
  const ClosureTrajectory& cl = c_.closure;
  const Eigen::Vector3d r_g_b = vehicle_.gripperOffsetBody();
  for (int i = 0; i <= 40; ++i) {
    const double tau = cl.duration() * i / 40.0;
    VehicleState s;
    ASSERT_EQ(flatToState(vehicle_, cl.evaluate(tau), &s), FlatMapStatus::kOk);
    // Attitude from the flat map (not the closure's own rotation): eq. 3.1a/3.1b.
    const Eigen::Vector3d r_g = s.position + s.R_W_B * r_g_b;
    const Eigen::Vector3d v_g = s.velocity + s.R_W_B * s.omega_B.cross(r_g_b);
    EXPECT_LT((r_g - cl.targetPosition(tau)).norm(), 1e-9) << "tau " << tau;
    EXPECT_LT((v_g - c_.target_velocity).norm(), 1e-9) << "tau " << tau;
    EXPECT_LT((s.R_W_B - cl.attitude(tau)).norm(), 1e-9) << "tau " << tau;
    EXPECT_NEAR(s.thrust, cl.thrust(tau), 1e-9) << "tau " << tau;
  }
}

TEST_P(ClosureTest, FlatOutputDerivativesMatchFiniteDifferences) {
  const ClosureTrajectory& cl = c_.closure;
  const double h = 1e-5;
  for (int i = 1; i < 8; ++i) {
    const double tau = cl.duration() * i / 8.0;
    const FlatOutput f = cl.evaluate(tau), a = cl.evaluate(tau - h), b = cl.evaluate(tau + h);
    const auto check = [&](const Eigen::Vector3d& d, const Eigen::Vector3d& lo,
                           const Eigen::Vector3d& hi, const char* what) {
      EXPECT_LT(((hi - lo) / (2 * h) - d).norm(), 2e-6 * (1.0 + d.norm())) << what << " tau " << tau;
    };
    check(f.velocity, a.position, b.position, "velocity");
    check(f.acceleration, a.velocity, b.velocity, "acceleration");
    check(f.jerk, a.acceleration, b.acceleration, "jerk");
    check(f.snap, a.jerk, b.jerk, "snap");
    EXPECT_NEAR((b.yaw - a.yaw) / (2 * h), f.yaw_rate, 2e-6 * (1.0 + std::abs(f.yaw_rate)));
    EXPECT_NEAR((b.yaw_rate - a.yaw_rate) / (2 * h), f.yaw_acceleration,
                2e-5 * (1.0 + std::abs(f.yaw_acceleration)));
  }
}

INSTANTIATE_TEST_SUITE_P(
    ClassesAndSeeds, ClosureTest,
    ::testing::Combine(::testing::Values(ClosureClass::kHorizontal, ClosureClass::kVertical),
                       ::testing::ValuesIn(testing::seeds())));

class HorizontalClosureTest : public ::testing::TestWithParam<unsigned> {};

TEST_P(HorizontalClosureTest, RotorForcesAreConstantAndTheRateFollowsEq63) {
  testing::Random rng(GetParam());
  const VehicleParams v;
  const ClosureCase c = randomClosure(rng, ClosureClass::kHorizontal, v);
  const ClosureParams& p = c.closure.params();
  const double beta = v.gripper_zenith;
  // Independent force balance in the rotating frame: thrust balances gravity and the centripetal
  // acceleration of the CoM on its circle of radius rho sin(xi_g) (eq. 6.1a/b).
  const double omega = c.closure.horizontalRate();
  EXPECT_EQ(omega > 0 ? 1 : -1, p.direction);
  const double u1 = -v.mass * v.gravity / std::cos(p.xi + beta);
  EXPECT_NEAR(u1 * std::sin(p.xi + beta), v.mass * omega * omega * v.gripper_radius * std::sin(p.xi), 1e-9);
  VehicleState s0;
  ASSERT_EQ(flatToState(v, c.closure.evaluate(0.0), &s0), FlatMapStatus::kOk);
  EXPECT_NEAR(s0.thrust, u1, 1e-9);
  EXPECT_LT(s0.omega_dot_B.norm(), 1e-9);
  for (int i = 1; i <= 20; ++i) {
    const double tau = c.closure.duration() * i / 20.0;
    VehicleState s;
    ASSERT_EQ(flatToState(v, c.closure.evaluate(tau), &s), FlatMapStatus::kOk);
    EXPECT_LT((s.rotor_forces - s0.rotor_forces).norm(), 1e-9) << "tau " << tau;
    EXPECT_NEAR(c.closure.evaluate(tau).yaw_rate, omega, 1e-9);
  }
}

class VerticalClosureTest : public ::testing::TestWithParam<unsigned> {};

TEST_P(VerticalClosureTest, ForceBalance611HoldsAlongTheCircle) {
  testing::Random rng(GetParam());
  const VehicleParams v;
  const ClosureCase c = randomClosure(rng, ClosureClass::kVertical, v);
  const double beta = v.gripper_zenith, rho = v.gripper_radius, m = v.mass, g = v.gravity;
  for (int i = 0; i <= 20; ++i) {
    const double tau = c.closure.duration() * i / 20.0;
    VehicleState s;
    ASSERT_EQ(flatToState(v, c.closure.evaluate(tau), &s), FlatMapStatus::kOk);
    const std::array<double, 5> x = c.closure.xiDerivatives(tau);
    // 6.11a (radial) and 6.11b (tangential) with the flat map's thrust.
    EXPECT_NEAR(s.thrust * std::cos(beta), m * rho * x[1] * x[1] - m * g * std::cos(x[0]), 1e-9);
    EXPECT_NEAR(s.thrust * std::sin(beta), m * g * std::sin(x[0]) - m * rho * x[2], 1e-9);
    // The body rotates about the frame's y axis at xi_dot.
    EXPECT_NEAR(s.omega_B.norm(), std::abs(x[1]), 1e-9);
  }
  // xi(tau) solves the ODE: compare with second differences of the integrated xi (the truncation
  // error h^2/12 d4xi and the integration error / h^2 are both well below the bound).
  const double h = 1e-3, tau = 0.5 * c.closure.duration();
  const double xi_ddot_fd =
      (c.closure.xiDerivatives(tau + h)[0] - 2 * c.closure.xiDerivatives(tau)[0] +
       c.closure.xiDerivatives(tau - h)[0]) / (h * h);
  EXPECT_NEAR(xi_ddot_fd, c.closure.xiDerivatives(tau)[2], 1e-4);
}

TEST(VerticalClosure, ThrustDurationEndsWhereThrustVanishes) {
  const VehicleParams v;
  const double T = ClosureTrajectory::verticalThrustDuration(v, 0.3, -1.0, 10.0);
  ASSERT_GT(T, 0.0);
  ASSERT_LT(T, 10.0);
  ClosureParams p;
  p.closure_class = ClosureClass::kVertical;
  p.xi = 0.3;
  p.xi_rate = -1.0;
  p.duration = 0.999 * T;
  ClosureTrajectory cl;
  ASSERT_EQ(cl.create(v, p, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()), "");
  EXPECT_GT(cl.thrust(p.duration), 0.0);
  EXPECT_LT(cl.thrust(p.duration), 0.05 * v.mass * v.gravity);
  p.duration = 1.01 * T;
  const std::string why = cl.create(v, p, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  EXPECT_NE(why.find("thrust stays positive"), std::string::npos) << why;
}

TEST(HorizontalClosure, HoveringSpecialCase) {
  const VehicleParams v;
  ClosureParams p;
  p.xi = M_PI - v.gripper_zenith;
  p.duration = 0.5;
  ClosureTrajectory cl;
  ASSERT_EQ(cl.create(v, p, Eigen::Vector3d(0, 0, 0.5), Eigen::Vector3d::Zero()), "");
  EXPECT_EQ(cl.horizontalRate(), 0.0);
  VehicleState s;
  ASSERT_EQ(flatToState(v, cl.evaluate(0.2), &s), FlatMapStatus::kOk);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(s.rotor_forces(i), v.mass * v.gravity / 4, 1e-9);
  EXPECT_LT(cl.evaluate(0.2).velocity.norm(), 1e-12);
}

TEST(Closure, InadmissibleParametersSayWhy) {
  const VehicleParams v;
  ClosureTrajectory cl;
  ClosureParams p;
  p.xi = 1.0;  // > pi - beta = pi / 4
  std::string why = cl.create(v, p, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  EXPECT_NE(why.find("admissible interval"), std::string::npos) << why;
  p.xi = 0.0;  // directly above the target: infinite rate
  why = cl.create(v, p, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  EXPECT_NE(why.find("admissible interval"), std::string::npos) << why;
  p.xi = 0.5;
  p.direction = 0;
  why = cl.create(v, p, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  EXPECT_NE(why.find("direction"), std::string::npos) << why;
  p.direction = 1;
  p.duration = -0.1;
  why = cl.create(v, p, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  EXPECT_NE(why.find("duration"), std::string::npos) << why;
  p.duration = 0.1;
  p.zeta = std::nan("");
  why = cl.create(v, p, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  EXPECT_NE(why.find("finite"), std::string::npos) << why;
  VehicleParams side = v;
  side.gripper_zenith = M_PI_2;
  p.zeta = 0.0;
  p.closure_class = ClosureClass::kVertical;
  why = cl.create(side, p, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  EXPECT_NE(why.find("cos(beta) = 0"), std::string::npos) << why;
}

INSTANTIATE_TEST_SUITE_P(Seeds, HorizontalClosureTest, ::testing::ValuesIn(testing::seeds()));
INSTANTIATE_TEST_SUITE_P(Seeds, VerticalClosureTest, ::testing::ValuesIn(testing::seeds()));

}  // namespace
}  // namespace quad_grasp_planner
