// Forward and inverse flat maps (thesis ch. 4): finite differences, Newton-Euler, round trips,
// hover, degenerate inputs. Every expected value is computed independently of the map under test.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "quad_grasp_planner/flat_map.h"
#include "quad_grasp_planner/geometry.h"
#include "test_utils.h"

namespace quad_grasp_planner {
namespace {

using testing::PolynomialFlatTrajectory;

VehicleState stateAt(const VehicleParams& v, const PolynomialFlatTrajectory& traj, double t) {
  VehicleState s;
  EXPECT_EQ(flatToState(v, traj.at(t), &s), FlatMapStatus::kOk) << "t = " << t;
  return s;
}

// Everything the inverse map can be given, read off a forward map's state (torque included).
InverseFlatInput inverseInputFrom(const VehicleState& s) {
  InverseFlatInput in;
  in.position = s.position;
  in.velocity = s.velocity;
  in.R_W_B = s.R_W_B;
  in.omega_B = s.omega_B;
  in.thrust = s.thrust;
  in.thrust_rate = s.thrust_rate;
  in.thrust_acceleration = s.thrust_acceleration;
  in.has_torque = true;
  in.torque_B = s.torque_B;
  return in;
}

class FlatMapTest : public ::testing::TestWithParam<unsigned> {};

TEST_P(FlatMapTest, AttitudeIsARotationWithTheRequestedYawAndThrustAxis) {
  testing::Random rng(GetParam());
  const VehicleParams v;
  const PolynomialFlatTrajectory traj(rng);
  for (double t = 0.0; t <= 1.0; t += 0.25) {
    const FlatOutput f = traj.at(t);
    const VehicleState s = stateAt(v, traj, t);
    const Eigen::Matrix3d& R = s.R_W_B;
    EXPECT_TRUE((R.transpose() * R).isIdentity(1e-12));
    EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
    // Newton: m a = u1 z_B - m g e3 (eq. 2.7).
    EXPECT_TRUE((v.mass * f.acceleration)
                    .isApprox(s.thrust * R.col(2) - v.mass * v.gravity * Eigen::Vector3d::UnitZ(), 1e-12));
    // The ZYX yaw of R (eq. 2.2c) is the requested yaw on the branch cos(roll) > 0.
    const Eigen::Vector3d rpy = rpyFromRotation(R);
    if (std::cos(rpy.x()) > 0.0 && std::cos(rpy.y()) > 0.0) {
      EXPECT_NEAR(wrapToPi(rpy.z() - f.yaw), 0.0, 1e-9);
    }
    double yaw = 0.0;
    ASSERT_TRUE(flatYawFromRotation(R, &yaw));
    EXPECT_NEAR(wrapToPi(yaw - f.yaw), 0.0, 1e-9);
  }
}

TEST_P(FlatMapTest, BodyRatesAndAccelerationsMatchFiniteDifferences) {
  testing::Random rng(GetParam());
  const VehicleParams v;
  const PolynomialFlatTrajectory traj(rng);
  const double h = 1e-5;
  for (double t = 0.1; t <= 0.9; t += 0.2) {
    const VehicleState s = stateAt(v, traj, t);
    // omega_B = vee(R^T R_dot) (eq. 2.3), R_dot by central differences.
    const Eigen::Matrix3d R_dot =
        (stateAt(v, traj, t + h).R_W_B - stateAt(v, traj, t - h).R_W_B) / (2 * h);
    const Eigen::Vector3d omega_fd = vee(s.R_W_B.transpose() * R_dot);
    EXPECT_LT((omega_fd - s.omega_B).norm(), 1e-6 * (1.0 + s.omega_B.norm()))
        << "t = " << t << " fd " << omega_fd.transpose() << " map " << s.omega_B.transpose();
    const Eigen::Vector3d omega_dot_fd =
        (stateAt(v, traj, t + h).omega_B - stateAt(v, traj, t - h).omega_B) / (2 * h);
    EXPECT_LT((omega_dot_fd - s.omega_dot_B).norm(), 1e-5 * (1.0 + s.omega_dot_B.norm()))
        << "t = " << t << " fd " << omega_dot_fd.transpose() << " map " << s.omega_dot_B.transpose();
    const double thrust_rate_fd =
        (stateAt(v, traj, t + h).thrust - stateAt(v, traj, t - h).thrust) / (2 * h);
    EXPECT_NEAR(thrust_rate_fd, s.thrust_rate, 1e-6 * (1.0 + std::abs(s.thrust_rate)));
    const double thrust_acc_fd =
        (stateAt(v, traj, t + h).thrust_rate - stateAt(v, traj, t - h).thrust_rate) / (2 * h);
    EXPECT_NEAR(thrust_acc_fd, s.thrust_acceleration, 1e-5 * (1.0 + std::abs(s.thrust_acceleration)));
  }
}

// A loaded vehicle's flat output is its centre of mass (centreOfMassOutput): r_C = r_B + R c, its velocity
// the derivative of that along a trajectory, and bodyOriginOutput undoes it. The empty vehicle: unchanged.
TEST_P(FlatMapTest, TheCentreOfMassOutputIsTheBodyOriginMovedByRcAndRoundTrips) {
  testing::Random rng(GetParam());
  const VehicleParams empty;
  const VehicleParams v = empty.withPayload(0.02);
  ASSERT_GT(v.com_offset.norm(), 0.02);
  const PolynomialFlatTrajectory traj(rng);
  const double h = 1e-5;
  for (double t = 0.1; t <= 0.9; t += 0.2) {
    const FlatOutput body = traj.at(t);
    const FlatOutput com = centreOfMassOutput(v, body);
    const VehicleState s = stateAt(v, traj, t);
    EXPECT_LT((com.position - (body.position + s.R_W_B * v.com_offset)).norm(), 1e-12);
    EXPECT_EQ(com.acceleration, body.acceleration);
    EXPECT_EQ(com.jerk, body.jerk);
    EXPECT_EQ(com.yaw, body.yaw);
    const Eigen::Vector3d ahead = traj.at(t + h).position + stateAt(v, traj, t + h).R_W_B * v.com_offset;
    const Eigen::Vector3d behind = traj.at(t - h).position + stateAt(v, traj, t - h).R_W_B * v.com_offset;
    EXPECT_LT(((ahead - behind) / (2 * h) - com.velocity).norm(), 1e-6 * (1.0 + com.velocity.norm()));
    const FlatOutput back = bodyOriginOutput(v, com, s);
    EXPECT_LT((back.position - body.position).norm(), 1e-12);
    EXPECT_LT((back.velocity - body.velocity).norm(), 1e-12);
    const FlatOutput same = centreOfMassOutput(empty, body);
    EXPECT_EQ(same.position, body.position);
    EXPECT_EQ(same.velocity, body.velocity);
  }
}

TEST_P(FlatMapTest, TorquesCloseNewtonEulerWithTheFullInertia) {
  testing::Random rng(GetParam());
  const VehicleParams v;
  const PolynomialFlatTrajectory traj(rng);
  const double h = 1e-5;
  for (double t = 0.1; t <= 0.9; t += 0.2) {
    const VehicleState s = stateAt(v, traj, t);
    // Independent: omega from differences of R, omega_dot from differences of those omegas.
    const auto omega_fd = [&](double tc) {
      const Eigen::Matrix3d R_dot =
          (stateAt(v, traj, tc + h).R_W_B - stateAt(v, traj, tc - h).R_W_B) / (2 * h);
      return Eigen::Vector3d(vee(stateAt(v, traj, tc).R_W_B.transpose() * R_dot));
    };
    const double H = 1e-3;
    const Eigen::Vector3d w = omega_fd(t);
    const Eigen::Vector3d w_dot = (omega_fd(t + H) - omega_fd(t - H)) / (2 * H);
    const Eigen::Vector3d tau = v.inertia * w_dot + w.cross(v.inertia * w);
    EXPECT_LT((tau - s.torque_B).norm(), 2e-5 * (1.0 + s.torque_B.norm()))
        << "t = " << t << " independent " << tau.transpose() << " map " << s.torque_B.transpose();
    // Allocation closes: the rotor forces produce the thrust and torque.
    const Eigen::Vector4d wrench = v.wrenchFromRotorForces(s.rotor_forces);
    EXPECT_NEAR(wrench(0), s.thrust, 1e-9);
    EXPECT_TRUE(wrench.tail<3>().isApprox(s.torque_B, 1e-9));
  }
}

TEST_P(FlatMapTest, InverseMapRoundTripsNonHoverStates) {
  testing::Random rng(GetParam());
  const VehicleParams v;
  const PolynomialFlatTrajectory traj(rng);
  for (double t = 0.0; t <= 1.0; t += 0.1) {
    const FlatOutput f = traj.at(t);
    const VehicleState s = stateAt(v, traj, t);
    const InverseFlatInput in = inverseInputFrom(s);
    FlatOutput back;
    ASSERT_EQ(stateToFlat(v, in, &back), FlatMapStatus::kOk);
    EXPECT_TRUE(back.position.isApprox(f.position, 1e-12));
    EXPECT_TRUE(back.velocity.isApprox(f.velocity, 1e-12));
    EXPECT_LT((back.acceleration - f.acceleration).norm(), 1e-9);
    EXPECT_LT((back.jerk - f.jerk).norm(), 1e-9);
    EXPECT_LT((back.snap - f.snap).norm(), 1e-8);
    EXPECT_NEAR(wrapToPi(back.yaw - f.yaw), 0.0, 1e-9);
    EXPECT_NEAR(back.yaw_rate, f.yaw_rate, 1e-9);
    EXPECT_NEAR(back.yaw_acceleration, f.yaw_acceleration, 1e-8);
  }
}

TEST_P(FlatMapTest, InverseWithoutThrustRateGivesTheMinimumNormJerk) {
  testing::Random rng(GetParam());
  const VehicleParams v;
  const PolynomialFlatTrajectory traj(rng);
  const FlatOutput f = traj.at(0.5);
  const VehicleState s = stateAt(v, traj, 0.5);
  InverseFlatInput in;
  in.R_W_B = s.R_W_B;
  in.omega_B = s.omega_B;
  in.thrust = s.thrust;
  FlatOutput back;
  ASSERT_EQ(stateToFlat(v, in, &back), FlatMapStatus::kOk);
  const Eigen::Vector3d z = s.R_W_B.col(2);
  // Same jerk orthogonal to z_B, none along it (eq. 4.15).
  EXPECT_LT(((f.jerk - f.jerk.dot(z) * z) - back.jerk).norm(), 1e-9);
  EXPECT_NEAR(back.jerk.dot(z), 0.0, 1e-9);
  EXPECT_NEAR(back.yaw_rate, f.yaw_rate, 1e-9);
  // And the forward map of that jerk gives back the same body rates.
  VehicleState again;
  back.snap.setZero();
  ASSERT_EQ(flatToState(v, back, &again), FlatMapStatus::kOk);
  EXPECT_LT((again.omega_B - s.omega_B).norm(), 1e-9);
}

// The Jacobian of the shaping's constraints differentiates the map in its two stages (shape_constraints.h):
// a jerk or yaw-rate change keeps the attitude, an acceleration change keeps the yaw's sine and cosine. Each
// must be the whole map's answer to the bit, or the stages are a different map.
TEST_P(FlatMapTest, TheTwoStagesAreTheWholeMapBitForBit) {
  testing::Random rng(GetParam());
  const VehicleParams v = VehicleParams().withPayload(0.02);  // a payload: the thrust's moment too
  const PolynomialFlatTrajectory traj(rng);
  const auto same = [](const VehicleState& a, const VehicleState& b) {
    return a.R_W_B == b.R_W_B && a.omega_B == b.omega_B && a.omega_dot_B == b.omega_dot_B && a.thrust == b.thrust &&
           a.thrust_rate == b.thrust_rate && a.thrust_acceleration == b.thrust_acceleration &&
           a.torque_B == b.torque_B && a.rotor_forces == b.rotor_forces;
  };
  for (double t = 0.0; t <= 1.0; t += 0.25) {
    const FlatOutput f = traj.at(t);
    VehicleState whole, staged;
    FlatAttitude attitude;
    ASSERT_EQ(flatToState(v, f, &whole, &attitude), FlatMapStatus::kOk);
    EXPECT_EQ(attitude.cos_yaw, std::cos(f.yaw));
    EXPECT_EQ(attitude.R_W_B, whole.R_W_B);
    FlatOutput g = f;
    g.jerk += Eigen::Vector3d(1e-7, -2e-7, 3e-7);
    g.yaw_rate += 1e-7;
    ASSERT_EQ(flatToState(v, g, &whole), FlatMapStatus::kOk);
    flatStateFromAttitude(v, attitude, g, &staged);
    EXPECT_TRUE(same(whole, staged)) << "t = " << t << ": the jerk and the yaw rate changed";
    g.acceleration += Eigen::Vector3d(-1e-7, 1e-7, 2e-7);
    ASSERT_EQ(flatToState(v, g, &whole), FlatMapStatus::kOk);
    FlatAttitude moved;
    ASSERT_EQ(flatAttitude(v, g.acceleration, attitude.cos_yaw, attitude.sin_yaw, &moved), FlatMapStatus::kOk);
    flatStateFromAttitude(v, moved, g, &staged);
    EXPECT_TRUE(same(whole, staged)) << "t = " << t << ": the acceleration changed";
  }
  // Free fall has no attitude, from either stage.
  FlatAttitude none;
  EXPECT_EQ(flatAttitude(v, -v.gravity * Eigen::Vector3d::UnitZ(), 1.0, 0.0, &none),
            FlatMapStatus::kThrustDirectionUndefined);
}

INSTANTIATE_TEST_SUITE_P(Seeds, FlatMapTest, ::testing::ValuesIn(testing::seeds()));

TEST(FlatMap, HoverGivesWeightThrustZeroTorqueEqualForces) {
  const VehicleParams v;
  for (double yaw : {0.0, 1.0, -2.5, 7.0}) {
    FlatOutput f;
    f.position = Eigen::Vector3d(1, 2, 3);
    f.yaw = yaw;
    VehicleState s;
    ASSERT_EQ(flatToState(v, f, &s), FlatMapStatus::kOk);
    EXPECT_NEAR(s.thrust, v.mass * v.gravity, 1e-12);
    EXPECT_LT(s.torque_B.norm(), 1e-15);
    EXPECT_LT(s.omega_B.norm(), 1e-15);
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(s.rotor_forces(i), v.mass * v.gravity / 4, 1e-12);
    EXPECT_TRUE(s.R_W_B.isApprox(rotZ(yaw), 1e-12));
  }
}

TEST(FlatMap, HoverWithAPayloadHoldsTheThrustMomentAboutTheShiftedCentreOfMass) {
  const VehicleParams loaded = VehicleParams().withPayload(0.05);
  FlatOutput f;
  f.position = Eigen::Vector3d(0, 0, 2);
  f.yaw = 0.3;
  VehicleState s;
  ASSERT_EQ(flatToState(loaded, f, &s), FlatMapStatus::kOk);
  EXPECT_NEAR(s.thrust, loaded.mass * loaded.gravity, 1e-12);
  // Moment of the rotor forces about the centre of mass, from the rotor geometry: zero at hover.
  const double l = loaded.arm_length;
  const Eigen::Vector3d rotors[4] = {{l, 0, 0}, {0, l, 0}, {-l, 0, 0}, {0, -l, 0}};
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  for (int i = 0; i < 4; ++i) {
    moment += (rotors[i] - loaded.com_offset).cross(s.rotor_forces(i) * Eigen::Vector3d::UnitZ());
  }
  moment.z() += loaded.drag_to_thrust * (s.rotor_forces(0) - s.rotor_forces(1) + s.rotor_forces(2) - s.rotor_forces(3));
  EXPECT_LT(moment.norm(), 1e-12) << moment.transpose();
  // The rotors on the gripper's side carry more (gripper at azimuth pi/4: rotors 1 and 2).
  EXPECT_GT(s.rotor_forces(0), s.rotor_forces(2));
  EXPECT_GT(s.rotor_forces(1), s.rotor_forces(3));
  // The inverse map reads the same hover back.
  const InverseFlatInput in = inverseInputFrom(s);
  FlatOutput back;
  ASSERT_EQ(stateToFlat(loaded, in, &back), FlatMapStatus::kOk);
  EXPECT_LT(back.snap.norm(), 1e-9);
  EXPECT_NEAR(back.yaw_acceleration, 0.0, 1e-9);
}

TEST(FlatMap, ConstantYawRateHoverSpinsAboutZ) {
  const VehicleParams v;
  FlatOutput f;
  f.yaw_rate = 0.7;
  VehicleState s;
  ASSERT_EQ(flatToState(v, f, &s), FlatMapStatus::kOk);
  EXPECT_TRUE(s.omega_B.isApprox(Eigen::Vector3d(0, 0, 0.7), 1e-12));
  // The full (non-diagonal) inertia makes the gyroscopic term non-zero even in a pure spin.
  EXPECT_TRUE(s.torque_B.isApprox(s.omega_B.cross(v.inertia * s.omega_B), 1e-12));
  EXPECT_GT(s.torque_B.head<2>().norm(), 0.0);
}

TEST(FlatMap, DegenerateInputsReturnAStatusNotNaN) {
  const VehicleParams v;
  VehicleState s;
  s.thrust = 42.0;  // sentinel: must stay untouched on failure
  FlatOutput f;
  f.acceleration = Eigen::Vector3d(0, 0, -v.gravity);  // free fall
  EXPECT_EQ(flatToState(v, f, &s), FlatMapStatus::kThrustDirectionUndefined);
  f.acceleration = Eigen::Vector3d(0, 5.0, -v.gravity);  // thrust along y_C with yaw 0: roll 90 deg
  EXPECT_EQ(flatToState(v, f, &s), FlatMapStatus::kRollSingular);
  f = FlatOutput();
  f.jerk.x() = std::nan("");
  EXPECT_EQ(flatToState(v, f, &s), FlatMapStatus::kNonFinite);
  f = FlatOutput();
  f.yaw_rate = std::numeric_limits<double>::infinity();
  EXPECT_EQ(flatToState(v, f, &s), FlatMapStatus::kNonFinite);
  EXPECT_EQ(s.thrust, 42.0);

  InverseFlatInput in;
  in.thrust = 0.0;
  FlatOutput out;
  EXPECT_EQ(stateToFlat(v, in, &out), FlatMapStatus::kThrustDirectionUndefined);
  in.thrust = 7.0;
  in.R_W_B = rotY(M_PI_2);  // pitch 90 deg: yaw undefined
  EXPECT_NE(stateToFlat(v, in, &out), FlatMapStatus::kOk);
  in.R_W_B = rotX(M_PI_2);  // roll 90 deg
  EXPECT_EQ(stateToFlat(v, in, &out), FlatMapStatus::kRollSingular);
  in.R_W_B.setIdentity();
  in.omega_B.x() = std::nan("");
  EXPECT_EQ(stateToFlat(v, in, &out), FlatMapStatus::kNonFinite);
}

TEST(FlatMap, UpsideDownAttitudesAreReconstructedOnTheirBranch) {
  // Pitch beyond 90 deg with zero roll is regular for the map (|y_C x z_B| = 1).
  const VehicleParams v;
  const Eigen::Matrix3d R = rotZ(0.3) * rotY(2.0);
  double yaw = 0.0;
  ASSERT_TRUE(flatYawFromRotation(R, &yaw));
  FlatOutput f;
  f.acceleration = 5.0 * R.col(2) - v.gravity * Eigen::Vector3d::UnitZ();
  f.yaw = yaw;
  VehicleState s;
  ASSERT_EQ(flatToState(v, f, &s), FlatMapStatus::kOk);
  EXPECT_TRUE(s.R_W_B.isApprox(R, 1e-12)) << s.R_W_B;
}

}  // namespace
}  // namespace quad_grasp_planner
