// SE(3) controller core: hover, attitude error properties, split = unsplit, allocation priorities,
// velocity estimation, the onboard loop's latency handling.
#include <gtest/gtest.h>

#include <random>

#include "quad_grasp_planner/geometry.h"
#include "quad_se3_controller/onboard_controller.h"
#include "quad_se3_controller/reference_trajectory.h"
#include "quad_se3_controller/se3_controller.h"

namespace quad_se3_controller {
namespace {

// The base station's angular acceleration in the desired body frame, back from a command's (measured and
// acting attitude R): the command carries its roll and pitch rows rotated into the acting frame and its yaw
// the desired frame's own (feedForwardAcceleration), so the desired frame's roll and pitch are solved for.
Eigen::Vector3d desiredFrameAcceleration(const AttitudeCommand& c, const Eigen::Matrix3d& R) {
  const Eigen::Matrix3d R_B_Bd = R.transpose() * c.R_W_Bd;
  Eigen::Vector3d d;
  d.z() = c.omega_dot_ref_B.z();
  d.head<2>() = R_B_Bd.topLeftCorner<2, 2>().inverse() * (c.omega_dot_ref_B.head<2>() - R_B_Bd.block<2, 1>(0, 2) * d.z());
  return d;
}

// The onboard loop's defaults with the motor-lag compensation off: the rotor forces it commands are the
// allocation's, without the lead-lag's history.
OnboardParams withoutMotorLag() {
  OnboardParams p;
  p.motor_time_constant = 0.0;
  return p;
}

// OnboardParams with `set` applied are refused by validate(), with a message that names `name`.
template <class Set>
void expectRefused(Set set, const char* name) {
  OnboardParams bad;
  set(&bad);
  EXPECT_NE(bad.validate().find(name), std::string::npos) << name;
}

class Rng {
 public:
  explicit Rng(unsigned seed) : e_(seed) {}
  double u(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(e_); }
  Eigen::Vector3d v(double m) { return Eigen::Vector3d(u(-m, m), u(-m, m), u(-m, m)); }
  Eigen::Matrix3d rotation() {
    return Eigen::Quaterniond(u(-1, 1), u(-1, 1), u(-1, 1), u(-1, 1)).normalized().toRotationMatrix();
  }

 private:
  std::mt19937 e_;
};

TEST(Se3Controller, HoverWithZeroErrorCommandsWeightAndNoTorque) {
  const VehicleParams v;
  const ControllerGains gains;
  BaseStationController base(v, gains);
  for (double yaw : {0.0, 1.2, -2.5}) {
    MocapState s;
    s.position = Eigen::Vector3d(1, 2, 3);
    s.R_W_B = quad_grasp_planner::rotZ(yaw);
    FlatOutput ref;
    ref.position = s.position;
    ref.yaw = yaw;
    const AttitudeCommand cmd = base.update(s, ref, 0.01);
    EXPECT_NEAR(cmd.thrust, v.mass * v.gravity, 1e-12);
    EXPECT_LT(cmd.attitude_torque_B.norm(), 1e-15);
    EXPECT_LT(cmd.omega_ref_B.norm(), 1e-15);
    const Eigen::Vector3d tau = onboardTorque(v, gains, cmd, Eigen::Vector3d::Zero());
    EXPECT_LT(tau.norm(), 1e-15);
    const Allocation a = allocate(v, cmd.thrust, tau);
    EXPECT_FALSE(a.saturated);
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(a.forces(i), v.mass * v.gravity / 4, 1e-12);
  }
}

TEST(Se3Controller, PositionGainScaleRemovesOnlyThePositionFeedback) {
  const VehicleParams v;
  const ControllerGains gains;
  BaseStationController base(v, gains);
  MocapState s;
  s.position = Eigen::Vector3d(0.05, -0.02, 3.01);  // off the reference
  FlatOutput ref;
  ref.position = Eigen::Vector3d(0, 0, 3);
  ref.acceleration = Eigen::Vector3d(0.5, 0, 0);
  MocapState on_reference = s;
  on_reference.position = ref.position;
  base.setPositionGainScale(0.0);
  const AttitudeCommand soft = base.update(s, ref, 0.01);
  const AttitudeCommand exact = base.update(on_reference, ref, 0.01);
  EXPECT_NEAR(soft.thrust, exact.thrust, 1e-12);
  EXPECT_TRUE(soft.R_W_Bd.isApprox(exact.R_W_Bd, 1e-12));
  base.setPositionGainScale(1.0);
  EXPECT_FALSE(base.update(s, ref, 0.01).R_W_Bd.isApprox(exact.R_W_Bd, 1e-6));
}

class Seeded : public ::testing::TestWithParam<unsigned> {};

TEST_P(Seeded, AttitudeErrorIsZeroSymmetricAndDoesNotUnwind) {
  Rng rng(GetParam());
  for (int i = 0; i < 50; ++i) {
    const Eigen::Matrix3d R = rng.rotation();
    EXPECT_LT(attitudeError(R, R).norm(), 1e-15);
    const Eigen::Vector3d axis = rng.v(1.0).normalized();
    const double angle = rng.u(0.0, 3.1);
    const Eigen::Matrix3d R_d = R * Eigen::AngleAxisd(angle, axis).toRotationMatrix();
    const Eigen::Vector3d e = attitudeError(R, R_d);
    EXPECT_NEAR(e.norm(), std::sin(angle), 1e-12);
    EXPECT_GT(e.dot(axis), 0.0) << "e_R points toward R_d (body axis of the rotation R -> R_d)";
    EXPECT_TRUE(attitudeError(R_d, R).isApprox(-e, 1e-12));
    // Antipodal quaternions are the same attitude: the same error, no unwinding.
    const Eigen::Quaterniond q(R_d), q_neg(-q.w(), -q.x(), -q.y(), -q.z());
    EXPECT_TRUE(attitudeError(R, q_neg.toRotationMatrix()).isApprox(e, 1e-12));
  }
}

TEST_P(Seeded, SplitLawEqualsTheUnsplitOneWithIdealSensorsAndLink) {
  Rng rng(GetParam());
  const VehicleParams v;
  const ControllerGains gains;
  BaseStationController base(v, gains);
  for (int i = 0; i < 20; ++i) {
    MocapState s;
    s.position = rng.v(2.0);
    s.velocity = rng.v(1.0);
    s.R_W_B = quad_grasp_planner::rotationFromRpy(rng.u(-0.5, 0.5), rng.u(-0.5, 0.5), rng.u(-3, 3));
    const Eigen::Vector3d w = rng.v(1.0);
    FlatOutput ref;
    ref.position = s.position + rng.v(0.2);
    ref.velocity = rng.v(1.0);
    ref.acceleration = rng.v(2.0);
    ref.jerk = rng.v(2.0);
    ref.snap = rng.v(2.0);
    ref.yaw = rng.u(-3, 3);
    ref.yaw_rate = rng.u(-1, 1);
    const AttitudeCommand cmd = base.update(s, ref, 0.01);
    const Eigen::Vector3d split = onboardTorque(v, gains, cmd, w);
    // The same desired attitude and rates, back in the desired frame.
    const Eigen::Matrix3d R_Bd_B = cmd.R_W_Bd.transpose() * s.R_W_B;
    const Eigen::Vector3d w_dot_d = desiredFrameAcceleration(cmd, s.R_W_B);
    ASSERT_TRUE(feedForwardAcceleration(R_Bd_B.transpose(), w_dot_d).isApprox(cmd.omega_dot_ref_B, 1e-12));
    const Eigen::Vector3d unsplit = attitudeTorque(v, gains, s.R_W_B, w, cmd.R_W_Bd, R_Bd_B * cmd.omega_ref_B, w_dot_d);
    EXPECT_LT((split - unsplit).norm(), 1e-12) << split.transpose() << " vs " << unsplit.transpose();
  }
}

TEST(Allocation, SaturationKeepsThrustAndRollPitchAndGivesUpYawFirst) {
  const VehicleParams v;
  const double thrust = v.mass * v.gravity;
  // A yaw torque far beyond what the rotors can give with this thrust.
  Allocation a = allocate(v, thrust, Eigen::Vector3d(0.2, -0.1, 0.5));
  EXPECT_TRUE(a.saturated);
  EXPECT_LT(a.yaw_scale, 1.0);
  EXPECT_EQ(a.roll_pitch_scale, 1.0);
  Eigen::Vector4d w = v.wrenchFromRotorForces(a.forces);
  EXPECT_NEAR(w(0), thrust, 1e-12);
  EXPECT_NEAR(w(1), 0.2, 1e-12);
  EXPECT_NEAR(w(2), -0.1, 1e-12);
  EXPECT_NEAR(w(3), a.yaw_scale * 0.5, 1e-12);
  EXPECT_GE(a.forces.minCoeff(), v.min_rotor_force - 1e-12);
  EXPECT_LE(a.forces.maxCoeff(), v.max_rotor_force + 1e-12);
  // Roll torque beyond the limits too: yaw goes to zero first, then roll/pitch is scaled, thrust stays.
  a = allocate(v, thrust, Eigen::Vector3d(3.0, 0.0, 0.1));
  w = v.wrenchFromRotorForces(a.forces);
  EXPECT_EQ(a.yaw_scale, 0.0);
  EXPECT_LT(a.roll_pitch_scale, 1.0);
  EXPECT_NEAR(w(0), thrust, 1e-12);
  EXPECT_GT(w(1), 0.0);
  // Thrust beyond four rotors: clamped, nothing else survives.
  a = allocate(v, 100.0, Eigen::Vector3d(0.1, 0.1, 0.1));
  EXPECT_NEAR(v.wrenchFromRotorForces(a.forces)(0), 4 * v.max_rotor_force, 1e-12);
  // Garbage in: finite forces out.
  a = allocate(v, std::nan(""), Eigen::Vector3d(std::nan(""), 0, 0));
  EXPECT_TRUE(a.forces.allFinite());
}

// allocate's yaw_reserve: the yaw torque takes only the room thrust and roll/pitch leave short of the band
// [F_min + r, F_max - r]; thrust and roll/pitch are untouched, and without the reserve the same yaw torque
// takes a rotor to its limit.
TEST(Allocation, TheYawsReserveKeepsItsTorqueFromTheRotorLimits) {
  const VehicleParams v;
  const double thrust = 4.0 * 7.5, r = 0.8;
  // Thrust and pitch put the rotors at 9.0 / 6.0 N (front and back: 7.5 -+ 1.5 N); a yaw torque asks 1.6 N more.
  const Eigen::Vector4d pitch_only = v.rotorForcesFromWrench(thrust, Eigen::Vector3d(0.0, 0.75, 0.0));
  ASSERT_NEAR(pitch_only.maxCoeff(), 9.0, 1e-9);
  const Eigen::Vector3d torque(0.0, 0.75, 4.0 * 1.6 * v.drag_to_thrust);
  const Allocation free = allocate(v, thrust, torque);
  const Allocation kept = allocate(v, thrust, torque, r);
  EXPECT_NEAR(free.forces.maxCoeff(), v.max_rotor_force, 1e-9) << "without the reserve the yaw takes a rotor to its limit";
  EXPECT_GT(free.yaw_scale, kept.yaw_scale);
  EXPECT_NEAR(kept.forces.maxCoeff(), v.max_rotor_force - r, 1e-9) << "the yaw took the front rotor to the band's edge";
  EXPECT_GE(kept.forces.minCoeff(), v.min_rotor_force + r - 1e-9);
  const Eigen::Vector4d w_free = v.wrenchFromRotorForces(free.forces), w_kept = v.wrenchFromRotorForces(kept.forces);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(w_kept(k), w_free(k), 1e-9) << "thrust and roll/pitch kept, row " << k;
  EXPECT_GT(w_kept(3), 0.0) << "some yaw torque still, from the rotors with room";
  // Where the band leaves room the reserve changes nothing.
  const Eigen::Vector3d small(0.05, -0.05, 0.01);
  EXPECT_TRUE((allocate(v, 4.0 * 4.0, small, r).forces - allocate(v, 4.0 * 4.0, small).forces).isZero(1e-12));
}

TEST(ScaledForInertia, EachAxisLoopKeepsItsBandwidthWithAPayload) {
  const VehicleParams v;
  const ControllerGains gains;
  EXPECT_TRUE(scaledForInertia(gains, v.inertia, v.inertia).kr.isApprox(gains.kr, 1e-12));
  for (const double payload : {0.02, 0.1}) {
    const Eigen::Matrix3d J = v.withPayload(payload).inertia;
    const ControllerGains g = scaledForInertia(gains, v.inertia, J);
    const Eigen::Matrix3d nominal_inverse = v.inertia.inverse(), loaded_inverse = J.inverse();
    for (int i = 0; i < 3; ++i) {
      // A unit attitude (and rate) error about axis i alone: the loaded body accelerates about i as the
      // empty one does, so the loop's bandwidth and damping stay what they were.
      const Eigen::Vector3d unit = Eigen::Vector3d::Unit(i);
      EXPECT_NEAR((loaded_inverse * (g.kr(i) * unit))(i), (nominal_inverse * (gains.kr(i) * unit))(i),
                  1e-9 * std::abs(nominal_inverse(i, i) * gains.kr(i)))
          << "payload " << payload << " kg, axis " << i;
      EXPECT_NEAR((loaded_inverse * (g.kw(i) * unit))(i), (nominal_inverse * (gains.kw(i) * unit))(i),
                  1e-9 * std::abs(nominal_inverse(i, i) * gains.kw(i)));
      // The payload 1 m out at the gripper: its products of inertia leave each axis less inertia than the
      // diagonal says, so the gains grow by less than J_ii did.
      EXPECT_GT(g.kr(i), gains.kr(i));
      EXPECT_LT(g.kr(i) / gains.kr(i), 0.9 * J(i, i) / v.inertia(i, i)) << "payload " << payload << " kg, axis " << i;
    }
  }
  // Without products of inertia the ratio is the diagonal's.
  const Eigen::Matrix3d diagonal = Eigen::Vector3d(0.02, 0.03, 0.05).asDiagonal();
  const Eigen::Matrix3d scaled_diagonal = 2.0 * diagonal;
  EXPECT_TRUE(scaledForInertia(gains, diagonal, scaled_diagonal).kw.isApprox(2.0 * gains.kw, 1e-12));
}

TEST(VelocityEstimator, ConvergesToTheTrueVelocityAndFiltersNoise) {
  VelocityEstimator est(0.3, 0.03);
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.001);
  const Eigen::Vector3d v(1.0, -0.5, 0.2);
  double sq = 0.0;
  int n = 0;
  for (int i = 0; i < 2000; ++i) {
    const double t = i * 0.005;
    est.update(t, v * t + Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
    if (i > 400) {
      sq += (est.velocity() - v).squaredNorm();
      ++n;
    }
  }
  const double rms = std::sqrt(sq / n);
  EXPECT_LT(rms, 0.1);  // raw differences of 1 mm noise at 200 Hz would give ~0.5 m/s
  // Latency prediction: the state is extrapolated to the instant asked for.
  EXPECT_NEAR((est.positionAt(est.stamp() + 0.02) - v * (est.stamp() + 0.02)).norm(), 0.0, 3e-3);
  EXPECT_NEAR((est.velocityAt(est.stamp() + 0.02) - v).norm(), 0.0, 0.1);
  // Out-of-order stamps are ignored.
  const Eigen::Vector3d before = est.velocity();
  est.update(1.0, Eigen::Vector3d(100, 100, 100));
  EXPECT_TRUE(est.velocity().isApprox(before));
}

TEST(OnboardController, LatencyCompensationBringsOnlyTheMeasuredAttitudeToThePresent) {
  // The vehicle tracks a reference that turns at a constant rate, exactly: the true e_R is zero at
  // every instant. The command was computed from a pose measured `latency` ago and from the reference
  // for the instant it arrives, so it carries e_R = w * latency. Once the onboard loop has brought the
  // measured attitude to the present with its gyro, e_R (hence K_R e_R) must be zero again.
  const VehicleParams v;
  ControllerGains gains;
  OnboardParams params;
  params.motor_time_constant = 0.0;
  OnboardController onboard(v, gains, params);
  const Eigen::Vector3d w(0.4, -0.3, 0.5);  // body rates [rad/s]
  const double latency = 0.02, dt = 0.002;
  double t = 0.0;
  for (; t < 0.1; t += dt) onboard.update(t, w, Eigen::Vector3d(0, 0, v.gravity));
  const Eigen::Matrix3d R_measured = Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d R_reference = Eigen::AngleAxisd(w.norm() * latency, w.normalized()).toRotationMatrix();
  AttitudeCommand cmd;
  cmd.thrust = v.mass * v.gravity;
  cmd.R_W_Bd = R_reference;
  cmd.omega_ref_B = w;
  cmd.attitude_error_B = attitudeError(R_measured, R_reference);
  cmd.attitude_torque_B = gains.kr.cwiseProduct(cmd.attitude_error_B);
  ASSERT_GT(cmd.attitude_torque_B.norm(), 1e-3);
  onboard.commandReceived(t, cmd, Eigen::Quaterniond(R_measured), t - latency);
  // Zero attitude error and zero rate error: the torque is the feed-forward (gyroscopic) term alone.
  const OnboardOutput out = onboard.update(t, w, Eigen::Vector3d(0, 0, v.gravity));
  const Eigen::Vector3d expected = w.cross(v.inertia * w);
  const Eigen::Vector4d f = v.rotorForcesFromWrench(cmd.thrust, expected);
  EXPECT_LT((out.forces - f).norm(), 0.02 * gains.kr.x() * latency) << out.forces.transpose() << " vs " << f.transpose();
}

TEST(OnboardController, CarriesTheThrustForwardWithItsRateBetweenPackets) {
  // A fast maneuver's thrust changes by tens of N/s: held for a packet period (10 ms) it lags by half
  // of it, a vertical acceleration error. Between packets the loop extrapolates u1 with the command's
  // du1/dt, as it does the reference's body rates; the rotor forces sum to it.
  const VehicleParams v;
  ControllerGains gains;
  OnboardParams params;
  params.motor_time_constant = 0.0;
  OnboardController onboard(v, gains, params);
  const double dt = 0.002;
  double t = 0.0;
  for (; t < 0.1; t += dt) onboard.update(t, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, v.gravity));
  AttitudeCommand cmd;
  cmd.thrust = v.mass * v.gravity;
  cmd.thrust_rate = 30.0;  // [N/s]
  onboard.commandReceived(t, cmd, Eigen::Quaterniond::Identity(), t);
  for (int k = 0; k < 5; ++k, t += dt) {
    const OnboardOutput out = onboard.update(t + dt, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, v.gravity));
    EXPECT_NEAR(out.forces.sum(), cmd.thrust + cmd.thrust_rate * (k + 1) * dt, 1e-9) << "after " << (k + 1) * dt << " s";
  }
}

// The torque's feed-forward between packets: a fast transfer's angular acceleration reverses by 30-90
// rad/s^2 in 40 ms, and held for a packet period it lags the plan's by half of it. The loop carries it
// forward with the rate the command gives (and the reference rate with it, to second order): on a ramp of
// the angular acceleration, with the body on the reference, the torque at every IMU sample between
// packets is the reference's of that instant, across a dropped packet too; a command without a rate holds it.
TEST(OnboardController, CarriesTheAngularAccelerationForwardWithItsRateBetweenPackets) {
  const VehicleParams v;
  const ControllerGains gains;
  OnboardParams params;
  params.motor_time_constant = 0.0;  // the loop's torque itself, not the lead-lag's
  OnboardController onboard(v, gains, params);
  const double dt = 0.002, c = 1500.0;  // an angular acceleration ramp [rad/s^3]
  const Eigen::Vector3d axis(1.0, 0.2, 0.0);
  const auto omega = [&](double s) -> Eigen::Vector3d { return (1.0 + 0.5 * c * s * s) * axis; };
  const auto omega_dot = [&](double s) -> Eigen::Vector3d { return c * s * axis; };
  const auto torque = [&](const OnboardOutput& out) -> Eigen::Vector3d { return v.wrenchFromRotorForces(out.forces).tail<3>(); };
  double t = 0.0;
  for (; t < 0.1 - 1e-9; t += dt) onboard.update(t, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, v.gravity));
  const double t0 = t;
  const auto send = [&](double at, double s, double rate) {
    AttitudeCommand cmd;
    cmd.thrust = v.mass * v.gravity;
    cmd.omega_ref_B = omega(s);
    cmd.omega_dot_ref_B = omega_dot(s);
    cmd.omega_ddot_ref_B = rate * axis;
    onboard.commandReceived(at, cmd, Eigen::Quaterniond::Identity(), at);  // e_R of its own instant: zero
  };
  double worst = 0.0, held = 0.0;
  for (int k = 0; k < 25; ++k) {  // 2 ms IMU samples, packets every 10 ms, the fourth one dropped
    if (k % 5 == 0 && k != 15) send(t, t - t0, c);
    const double s = t + dt - t0;
    const OnboardOutput out = onboard.update(t + dt, omega(s), Eigen::Vector3d(0, 0, v.gravity));
    t += dt;
    const Eigen::Vector3d w = omega(s), expected = w.cross(v.inertia * w) + v.inertia * omega_dot(s);
    worst = std::max(worst, (torque(out) - expected).norm());
    held = std::max(held, (v.inertia * (omega_dot(s) - omega_dot(5.0 * dt * (k / 5)))).norm());
  }
  EXPECT_LT(worst, 1e-9 * v.inertia.norm() * c) << "the torque trails the reference's";
  EXPECT_GT(held, 0.1) << "held, the feed-forward would have trailed by this much [N m]";
  // A command without a rate: its angular acceleration is held until the next.
  const double s = 0.02;
  send(t, s, 0.0);
  for (int k = 1; k <= 4; ++k) {  // the body on the reference extrapolated with the held acceleration
    const Eigen::Vector3d w = omega(s) + omega_dot(s) * k * dt;
    const OnboardOutput out = onboard.update(t + k * dt, w, Eigen::Vector3d(0, 0, v.gravity));
    EXPECT_LT((torque(out) - (w.cross(v.inertia * w) + v.inertia * omega_dot(s))).norm(), 1e-9 * v.inertia.norm() * c);
  }
}

// The body torque of the onboard loop's first output after a command with angular acceleration and jerk `jerk`
// (at rest, level, for a vehicle holding `payload` [kg]); `params`' lead-lag off, so the loop's torque itself.
Eigen::Vector3d previewedTorque(const VehicleParams& v, OnboardParams params, double payload, const Eigen::Vector3d& jerk) {
  params.motor_time_constant = 0.0;
  OnboardController onboard(v, ControllerGains(), params);
  double t = 0.0;
  for (; t < 0.1 - 1e-9; t += 0.002) onboard.update(t, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, v.gravity));
  AttitudeCommand cmd;
  cmd.thrust = (v.mass + payload) * v.gravity;
  cmd.payload_mass = payload;
  cmd.omega_dot_ref_B = Eigen::Vector3d(1.0, -0.5, 0.1);
  cmd.omega_ddot_ref_B = jerk;
  onboard.commandReceived(t, cmd, Eigen::Quaterniond::Identity(), t);
  const OnboardOutput out = onboard.update(t, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, v.gravity));
  EXPECT_FALSE(out.saturated) << "within the rotor limits: the allocation scales nothing " << out.forces.transpose();
  return v.wrenchFromRotorForces(out.forces).tail<3>();
}

// torque_preview carries the feed-forward's roll and pitch torque that much further ahead with the command's
// angular_jerk (the lag the compensated rotors are left with, as thrust_preview for the thrust), as a torque
// J j preview of the vehicle with the command's payload, whose yaw component is left out: the yaw torque is
// the same with and without it, also for a loaded vehicle whose products of inertia couple the axes.
TEST(OnboardController, ThePreviewCarriesTheRollAndPitchTorqueAheadButNotTheYawTorque) {
  const VehicleParams v;
  const Eigen::Vector3d jerk(100.0, -40.0, 20.0);  // [rad/s^3]
  const auto torque = [&](double preview, double payload) {
    OnboardParams params;
    params.torque_preview = preview;
    return previewedTorque(v, params, payload, jerk);
  };
  for (const double payload : {0.0, 0.02}) {
    SCOPED_TRACE(payload);
    const Eigen::Vector3d lead = torque(0.006, payload) - torque(0.0, payload);
    const Eigen::Vector3d expected = v.withPayload(payload).inertia * (0.006 * jerk);
    EXPECT_NEAR(lead.x(), expected.x(), 1e-9);
    EXPECT_NEAR(lead.y(), expected.y(), 1e-9);
    EXPECT_NEAR(lead.z(), 0.0, 1e-12) << "the yaw torque is not previewed";
    EXPECT_GT(lead.head<2>().norm(), 1e-3) << "a lead the rotors see [N m]";
  }
  expectRefused([](OnboardParams* p) { p->torque_preview = -0.001; }, "torque_preview");
}

// yaw_torque_preview carries the yaw torque's feed-forward ahead with the command's angular_jerk, by itself: the
// yaw torque has no motor lead (its allocation gain would turn the yaw feedback's steps into rotor limits), so
// without it the rotors' yaw part lags the motors' whole time constant behind a plan shaped through that lag.
// Only the yaw component changes, by the yaw row of J j preview for the command's payload.
TEST(OnboardController, TheYawPreviewCarriesTheYawTorqueAheadAlone) {
  const VehicleParams v;
  const Eigen::Vector3d jerk(100.0, -40.0, 20.0);  // [rad/s^3]
  const auto torque = [&](double yaw_preview, double payload) {
    OnboardParams params;
    params.torque_preview = 0.006;
    params.yaw_torque_preview = yaw_preview;
    return previewedTorque(v, params, payload, jerk);
  };
  for (const double payload : {0.0, 0.02}) {
    SCOPED_TRACE(payload);
    const Eigen::Vector3d lead = torque(0.01, payload) - torque(0.0, payload);
    const double expected = (v.withPayload(payload).inertia * (0.01 * jerk)).z();
    EXPECT_NEAR(lead.x(), 0.0, 1e-12);
    EXPECT_NEAR(lead.y(), 0.0, 1e-12);
    EXPECT_NEAR(lead.z(), expected, 1e-9);
    EXPECT_GT(std::abs(lead.z()), 1e-4) << "a yaw lead the rotors see [N m]";
  }
  expectRefused([](OnboardParams* p) { p->yaw_torque_preview = -0.001; }, "yaw_torque_preview");
  expectRefused([](OnboardParams* p) { p->yaw_torque_preview = 0.2; }, "yaw_torque_preview");
}

// failsafe_attitude_gain_scale: the failsafe levels with K_R times it (K_omega as tracking): from the same
// tilted attitude estimate, at rest, its roll and pitch torque is that fraction of the full gain's.
TEST(OnboardController, TheFailsafeLevelsWithItsScaledAttitudeGain) {
  const VehicleParams v;
  const ControllerGains gains;
  const auto torque = [&](double scale) {
    OnboardParams params;
    params.motor_time_constant = 0.0;
    params.failsafe_attitude_gain_scale = scale;
    params.failsafe_horizontal_gain = 0.0;  // level only: the levelling alone
    params.failsafe_integral_time = 0.0;    // and no integral: K_R alone
    OnboardController onboard(v, gains, params);
    AttitudeCommand cmd;
    cmd.thrust = v.mass * v.gravity;
    const Eigen::Quaterniond tilted(quad_grasp_planner::rotationFromRpy(0.05, -0.03, 0.2));
    onboard.commandReceived(0.0, cmd, tilted, 0.0);
    onboard.update(0.0, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, v.gravity));
    const OnboardOutput out = onboard.update(0.5, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, v.gravity));
    EXPECT_EQ(out.mode, OnboardMode::kFailsafe);
    EXPECT_FALSE(out.saturated);
    return Eigen::Vector3d(v.wrenchFromRotorForces(out.forces).tail<3>());
  };
  const Eigen::Vector3d full = torque(1.0), half = torque(0.5);
  EXPECT_GT(full.head<2>().norm(), 0.05) << "a levelling torque [N m]";
  EXPECT_NEAR(half.x(), 0.5 * full.x(), 1e-9);
  EXPECT_NEAR(half.y(), 0.5 * full.y(), 1e-9);
  expectRefused([](OnboardParams* p) { p->failsafe_attitude_gain_scale = 0.0; }, "failsafe_attitude_gain_scale");
}

// The onboard loop in closed loop with a rigid body: the vehicle `truth` (its payload, inertia and centre of
// mass; the loop knows what the last command said), the simulator's 20 ms first-order rotors, physics at
// 2 kHz, the IMU and the loop at 500 Hz, no noise. The packet at t = 0 carries `cmd`, the attitude q and
// the velocity v; then the link is silent.
struct LinkLost {
  LinkLost(const VehicleParams& vehicle, const OnboardParams& params, const AttitudeCommand& cmd, double payload,
           const Eigen::Quaterniond& attitude, const Eigen::Vector3d& rates_B, const Eigen::Vector3d& velocity)
      : v(vehicle), truth(vehicle.withPayload(payload)), params(params), onboard(vehicle, ControllerGains(), params),
        q(attitude), w(rates_B), vel(velocity) {
    rotors = command = Eigen::Vector4d::Constant(truth.mass * v.gravity / 4.0);
    AttitudeCommand c = cmd;
    c.velocity_W = velocity;
    onboard.update(0.0, w, Eigen::Vector3d(0, 0, v.gravity));
    onboard.commandReceived(0.0, c, q, 0.0);
  }
  double tilt() const { return std::acos(std::clamp((q * Eigen::Vector3d::UnitZ()).z(), -1.0, 1.0)); }
  // One physics step; every fourth the loop's.
  void step() {
    const double h = 0.0005;
    ++k;
    const Eigen::Vector4d wrench = v.wrenchFromRotorForces(rotors);
    const Eigen::Vector3d thrust_W = q * Eigen::Vector3d(0, 0, wrench(0));
    if (k % 4 == 0) {
      out = onboard.update(k * h, w, q.inverse() * thrust_W / truth.mass);
      command = out.forces;
    }
    rotors += (h / params.motor_time_constant) * (command - rotors);
    // about the loaded centre of mass: the thrust acts at the body origin
    const Eigen::Vector3d torque = wrench.tail<3>() - truth.com_offset.cross(wrench(0) * Eigen::Vector3d::UnitZ());
    w += h * truth.inertia.inverse() * (torque - w.cross(truth.inertia * w));
    q = (q * Eigen::Quaterniond(Eigen::AngleAxisd(w.norm() * h, w.normalized()))).normalized();
    vel += h * (thrust_W / truth.mass - v.gravity * Eigen::Vector3d::UnitZ());
  }
  double time() const { return 0.0005 * k; }
  const VehicleParams v, truth;
  const OnboardParams params;
  OnboardController onboard;
  Eigen::Quaterniond q;
  Eigen::Vector3d w, vel;
  Eigen::Vector4d rotors, command;
  OnboardOutput out;
  int k = 0;
};

// The failsafe levels a vehicle holding a target (0.02 kg at the 1 m gripper: three times the roll and pitch
// inertia) as it levels the empty one: K_R and K_omega both follow the inertia. From the 0.78 rad tilt a kill
// in a fast closure leaves, turning away from level at 1 rad/s (the levelling alone: no horizontal braking):
// it comes level within 0.6 s and swings back past it by at most 0.2 rad with the tracking gains (0.15; 0.40
// with K_omega unscaled) and 0.08 rad with half K_R (0.05; 0.32).
TEST(OnboardController, TheFailsafeLevelsALoadedVehicleWithoutSwingingBack) {
  const VehicleParams v;
  const double payload = 0.02;
  // the default (K_R as tracking) and controller.yaml's earlier half K_R, with how far each may swing back
  for (const auto& [scale, swing] : {std::pair{1.0, 0.2}, std::pair{0.5, 0.08}}) {
    OnboardParams params;  // motor_time_constant 0.02 s, as the simulator's rotors
    params.failsafe_attitude_gain_scale = scale;
    params.failsafe_horizontal_gain = 0.0;  // level only: the levelling alone
    AttitudeCommand cmd;
    cmd.thrust = (v.mass + payload) * v.gravity;
    cmd.payload_mass = payload;
    const Eigen::Vector3d axis = Eigen::Vector3d(1.0, -1.0, 0.0).normalized();
    const Eigen::Quaterniond q(Eigen::AngleAxisd(0.78, axis) * Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()));
    LinkLost flight(v, params, cmd, payload, q, q.inverse() * (1.0 * axis), Eigen::Vector3d::Zero());
    double first_level = -1.0, worst_after = 0.0, largest = 0.0;
    while (flight.time() < 1.2) {
      flight.step();
      ASSERT_TRUE(flight.out.forces.allFinite());
      if (flight.time() > params.command_timeout + 0.01) {
        ASSERT_EQ(flight.out.mode, OnboardMode::kFailsafe);
      }
      largest = std::max(largest, flight.tilt());
      if (first_level < 0.0 && flight.tilt() < 0.05) first_level = flight.time();
      if (first_level >= 0.0) worst_after = std::max(worst_after, flight.tilt());
    }
    EXPECT_GT(first_level, 0.0) << "scale " << scale << ": never within 0.05 rad of level";
    EXPECT_LT(first_level, 0.6) << "scale " << scale << " [s]";
    EXPECT_LT(worst_after, swing) << "scale " << scale << ": swung back past level [rad]";
    EXPECT_LT(largest, 1.2) << "scale " << scale << " [rad]";
  }
}

// The failsafe brakes the horizontal velocity the link died at and levels out a moment it was not told of:
// 2.4 m/s sideways (a departure's), holding a target the last command did not carry (its 18 mm shift of the
// centre of mass, 0.14 N m at hover thrust). Within 3 s it is below 0.15 m/s, never tilted past
// failsafe_max_tilt by more than the moment's own 0.07 rad, and within 0.02 rad of level by the integral. Level only (gain 0)
// it coasts on at 2.4 m/s; without the integral the braking holds the moment's tilt off with one of its own,
// which takes a horizontal speed to ask for: it drifts on at some 0.4 m/s.
TEST(OnboardController, TheFailsafeBrakesTheHorizontalVelocityAndLevelsOutAnUnknownMoment) {
  const VehicleParams v;
  AttitudeCommand cmd;  // the empty vehicle's: the target was grasped after the last packet
  cmd.thrust = v.mass * v.gravity;
  const Eigen::Quaterniond level(Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()));
  const Eigen::Vector3d sideways(0.5, -2.35, 0.0);  // [m/s]
  const auto fly = [&](const OnboardParams& params, double* most_tilted) {
    LinkLost flight(v, params, cmd, 0.02, level, Eigen::Vector3d::Zero(), sideways);
    *most_tilted = 0.0;
    while (flight.time() < 3.0) {
      flight.step();
      if (flight.time() > 0.5) *most_tilted = std::max(*most_tilted, flight.tilt());
    }
    return flight;
  };
  const OnboardParams params;
  double most = 0.0;
  const LinkLost braked = fly(params, &most);
  EXPECT_LT(braked.vel.head<2>().norm(), 0.15) << "[m/s] after 3 s";
  EXPECT_LT(most, params.failsafe_max_tilt + 0.08) << "[rad] (the unknown moment's 0.07 until the integral takes it)";
  EXPECT_LT(braked.tilt(), 0.02) << "[rad] after 3 s";
  OnboardParams level_only = params;
  level_only.failsafe_horizontal_gain = 0.0;
  EXPECT_GT(fly(level_only, &most).vel.head<2>().norm(), 2.0) << "level only, it coasts on [m/s]";
  OnboardParams no_integral = params;
  no_integral.failsafe_integral_time = 0.0;
  EXPECT_GT(fly(no_integral, &most).vel.head<2>().norm(), 0.3)
      << "without the integral the unknown moment's tilt is held off by a drift [m/s]";
  expectRefused([](OnboardParams* p) { p->failsafe_max_tilt = 1.3; }, "failsafe_max_tilt");
  expectRefused([](OnboardParams* p) { p->failsafe_integral_time = -1.0; }, "failsafe_integral_time");
}

// The failsafe knows it has landed when the descent it asks is not made: on a vertical line, the loop descends
// at its 0.3 m/s without ever calling itself landed; on the floor (the specific force the floor's, the
// estimate 0.02 rad off the vehicle's true level, as the floor levels a vehicle that touched down tilted)
// it goes to the rotors' minimum within failsafe_landed_time and stays there, where flying its drifting
// estimate lifted the vehicle off again (0.07 rad off: 12 s after the touchdown); packets resuming bring it
// back to tracking.
TEST(OnboardController, TheFailsafeLandsAndStaysLanded) {
  const VehicleParams v;
  const ControllerGains gains;
  OnboardParams params;
  params.motor_time_constant = 0.0;
  OnboardController onboard(v, gains, params);
  AttitudeCommand cmd;
  cmd.thrust = v.mass * v.gravity;
  cmd.velocity_W = Eigen::Vector3d::Zero();
  onboard.update(0.0, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, v.gravity));
  onboard.commandReceived(0.0, cmd, Eigen::Quaterniond::Identity(), 0.0);
  const double dt = 0.002;
  double t = 0.0, vz = 0.0, z = 3.0;
  Eigen::Vector3d f(0, 0, v.gravity);
  OnboardOutput out;
  for (; t < 4.0; t += dt) {  // in the air, level: a vertical line
    out = onboard.update(t + dt, Eigen::Vector3d::Zero(), f);
    ASSERT_FALSE(out.landed) << "at " << t << " s, " << vz << " m/s";
    const double thrust = v.wrenchFromRotorForces(out.forces)(0);
    vz += dt * (thrust / v.mass - v.gravity);
    z += dt * vz;
    f = Eigen::Vector3d(0, 0, thrust / v.mass);
  }
  EXPECT_EQ(out.mode, OnboardMode::kFailsafe);
  EXPECT_NEAR(vz, -params.failsafe_descent_rate, 0.02) << "[m/s]";
  // Touchdown: the floor stops it, and the vehicle rests level while the estimate has it 0.02 rad tilted.
  OnboardController resting(v, gains, params);
  resting.update(0.0, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, v.gravity));
  resting.commandReceived(0.0, cmd, Eigen::Quaterniond(Eigen::AngleAxisd(0.02, Eigen::Vector3d::UnitX())), 0.0);
  double landed_at = -1.0;
  for (t = 0.0; t < 20.0; t += dt) {
    out = resting.update(t + dt, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, v.gravity));
    if (out.landed && landed_at < 0.0) landed_at = t + dt;
    if (landed_at >= 0.0) {
      ASSERT_TRUE(out.landed) << "at " << t << " s";
      ASSERT_EQ(out.forces, Eigen::Vector4d::Constant(v.min_rotor_force));
    }
  }
  EXPECT_GT(landed_at, params.command_timeout + params.failsafe_landed_time - dt - 1e-9) << "[s]";
  EXPECT_LT(landed_at, params.command_timeout + params.failsafe_landed_time + 0.05) << "[s]";
  resting.commandReceived(t, cmd, Eigen::Quaterniond::Identity(), t);
  out = resting.update(t + dt, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, v.gravity));
  EXPECT_EQ(out.mode, OnboardMode::kTracking);
  EXPECT_FALSE(out.landed);
  EXPECT_NEAR(v.wrenchFromRotorForces(out.forces)(0), cmd.thrust, 1e-6) << "[N]";
  expectRefused([](OnboardParams* p) { p->failsafe_landed_time = -1.0; }, "failsafe_landed_time");
}

// A packet resets the failsafe's attitude estimate to the measured attitude it carries, brought to the
// present with the gyro samples since it was measured, as the attitude error is: reset to the measurement
// alone the estimate lagged a turning vehicle by its rate times the latency.
TEST(OnboardController, ThePacketsMeasuredAttitudeIsBroughtToThePresentForTheFailsafe) {
  const VehicleParams v;
  OnboardController onboard(v, ControllerGains(), withoutMotorLag());
  const Eigen::Vector3d w(1.2, -0.8, 0.3);  // [rad/s], constant
  for (int k = 0; k <= 25; ++k) onboard.update(0.002 * k, w, Eigen::Vector3d(0, 0, v.gravity));
  const Eigen::Quaterniond measured(quad_grasp_planner::rotationFromRpy(0.3, -0.2, 1.0));
  const double measured_at = 0.030, now = 0.050;
  AttitudeCommand cmd;
  cmd.thrust = v.mass * v.gravity;
  onboard.commandReceived(now, cmd, measured, measured_at);
  const Eigen::Quaterniond expected = measured * Eigen::Quaterniond(Eigen::AngleAxisd(w.norm() * (now - measured_at), w.normalized()));
  EXPECT_LT(onboard.attitudeEstimate().angularDistance(expected), 1e-9) << "[rad]";
  EXPECT_GT(measured.angularDistance(expected), 0.02) << "the latency matters [rad]";
}

// thrust_preview carries the thrust that much further ahead with the command's rate: on a thrust ramp,
// once the lead-lag has settled, the rotors (a first-order lag of 20 ms on what the loop commands, as in
// the simulator) run exactly rate x preview ahead of where they run without it.
TEST(OnboardController, ThePreviewCarriesTheThrustAheadOnARamp) {
  const VehicleParams v;
  const ControllerGains gains;
  const double dt = 0.002, hover = v.mass * v.gravity, rate = 30.0;  // a thrust ramp of 30 N/s
  const auto rotors = [&](double preview) {
    OnboardParams params;  // motor_time_constant 0.02 s (the simulator's), motor_lead_filter 0.006 s
    params.thrust_preview = preview;
    OnboardController onboard(v, gains, params);
    double t = 0.0;
    for (; t < 0.1 - 1e-9; t += dt) onboard.update(t, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, v.gravity));
    const double t0 = t;
    double response = hover;
    for (int k = 0; k < 150; ++k) {  // commands every 10 ms on the ramp, each for its own instant
      if (k % 5 == 0) {
        AttitudeCommand cmd;
        cmd.thrust = hover + rate * (t - t0);
        cmd.thrust_rate = rate;
        onboard.commandReceived(t, cmd, Eigen::Quaterniond::Identity(), t);
      }
      t += dt;
      const OnboardOutput out = onboard.update(t, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, v.gravity));
      response += (1.0 - std::exp(-dt / params.motor_time_constant)) * (out.forces.sum() - response);
    }
    return response - (hover + rate * (t - t0));  // ahead (+) of the ramp [N]
  };
  const double without = rotors(0.0), with = rotors(0.01);
  EXPECT_LT(without, 0.0) << "the rotors trail the ramp";
  EXPECT_NEAR(with - without, rate * 0.01, 1e-6);
  expectRefused([](OnboardParams* p) { p->thrust_preview = -0.001; }, "thrust_preview");
}

TEST(BaseStationController, SendsTheReferencesThrustRate) {
  // On a reference whose thrust rises (vertical jerk), the command carries du1/dt = m j_z for a vehicle
  // on its reference; floored at min_thrust_ratio it carries none (the floor is held).
  const VehicleParams v;
  ControllerGains gains;
  MocapState s;
  s.position = Eigen::Vector3d(0, 0, 1);
  FlatOutput ref;
  ref.position = s.position;
  ref.jerk = Eigen::Vector3d(0, 0, 4.0);
  const AttitudeCommand cmd = BaseStationController(v, gains).update(s, ref, 0.01);
  EXPECT_NEAR(cmd.thrust_rate, v.mass * 4.0, 1e-9);
  ref.acceleration = Eigen::Vector3d(0, 0, -0.95 * v.gravity);  // nearly free fall: thrust on its floor
  EXPECT_EQ(BaseStationController(v, gains).update(s, ref, 0.01).thrust_rate, 0.0);
}

// Tilted and yawed (the flat yaw couples pitch into yaw there), with the vehicle level and off its
// reference: the feedback corrects the roll and pitch accelerations the command asks for, not the yaw
// axis', which stays the reference's (the correction turned into yaw torque saturated rotors).
TEST(BaseStationController, TheYawAccelerationIsTheReferencesWhereTheFeedbackCorrectsRollAndPitch) {
  const VehicleParams v;
  const ControllerGains gains;
  MocapState s;
  s.position = Eigen::Vector3d(0.05, -0.03, 1.02);
  s.velocity = Eigen::Vector3d(0.2, 0.1, 0.0);
  FlatOutput ref;
  ref.position = Eigen::Vector3d(0, 0, 1);
  ref.acceleration = Eigen::Vector3d(8.0, 0.0, 1.0);
  ref.jerk = Eigen::Vector3d(0.0, 5.0, 0.0);
  ref.snap = Eigen::Vector3d(0.0, 0.0, 20.0);
  ref.yaw = 0.6;
  ref.yaw_rate = 0.5;
  quad_grasp_planner::VehicleState planned;
  ASSERT_EQ(quad_grasp_planner::flatToState(v, ref, &planned), quad_grasp_planner::FlatMapStatus::kOk);
  const AttitudeCommand cmd = BaseStationController(v, gains).update(s, ref, 0.01);
  // Back in the desired body frame (the command carries roll and pitch in the acting one, here the measured).
  const Eigen::Vector3d w_dot = desiredFrameAcceleration(cmd, s.R_W_B);
  EXPECT_NEAR(cmd.omega_dot_ref_B.z(), w_dot.z(), 1e-15) << "the command's yaw acceleration is the desired frame's";
  EXPECT_NEAR(w_dot.z(), planned.omega_dot_B.z(), 2e-3);  // (J_yz is 2.4e-4 of J_zz)
  EXPECT_NEAR(v.inertia.row(2).dot(w_dot), v.inertia.row(2).dot(planned.omega_dot_B), 1e-12) << "the plan's yaw torque";
  EXPECT_GT((w_dot.head<2>() - planned.omega_dot_B.head<2>()).norm(), 1.0) << "roll and pitch are corrected";
  // Holding a payload, the products of inertia are some 0.007 kg m^2: the yaw torque stays the plan's
  // (its yaw acceleration does not: 1.5 rad/s^2 apart here), so the corrections in roll and pitch make
  // none (with the plan's yaw acceleration they made 0.045 N m, 3.2 N of rotor differential).
  const double payload = 0.02;
  BaseStationController loaded(v, gains);
  loaded.setPayload(payload);
  const Eigen::Matrix3d J = v.withPayload(payload).inertia;
  quad_grasp_planner::VehicleState planned_loaded;
  ASSERT_EQ(quad_grasp_planner::flatToState(v.withPayload(payload), ref, &planned_loaded), quad_grasp_planner::FlatMapStatus::kOk);
  const AttitudeCommand held = loaded.update(s, ref, 0.01);
  const Eigen::Vector3d held_w_dot = desiredFrameAcceleration(held, s.R_W_B);
  EXPECT_NEAR(J.row(2).dot(held_w_dot), J.row(2).dot(planned_loaded.omega_dot_B), 1e-12) << "the plan's yaw torque";
  EXPECT_GT((held_w_dot.head<2>() - planned_loaded.omega_dot_B.head<2>()).norm(), 1.0) << "roll and pitch are corrected";
  // Across a payload change (the snap smoothing's window straddling a pick's closure -> departure
  // junction) the plan's yaw torque is taken with the plan's payload (setPlanPayload), blended there, while
  // the command keeps the held vehicle's inertia: empty, its yaw torque is the plan-payload vehicle's.
  for (const double plan_payload : {0.0, 0.005, 0.02}) {
    SCOPED_TRACE(plan_payload);
    BaseStationController empty(v, gains);
    empty.setPlanPayload(plan_payload);
    const AttitudeCommand c = empty.update(s, ref, 0.01);
    const Eigen::Vector3d c_w_dot = desiredFrameAcceleration(c, s.R_W_B);
    EXPECT_NEAR(v.inertia.row(2).dot(c_w_dot), v.withPayload(plan_payload).inertia.row(2).dot(planned.omega_dot_B), 1e-12);
  }
  BaseStationController blended(v, gains);
  blended.setPlanPayload(0.02);
  const AttitudeCommand c = blended.update(s, ref, 0.01);
  EXPECT_GT(std::abs(v.inertia.row(2).dot(desiredFrameAcceleration(c, s.R_W_B)) -
                     v.inertia.row(2).dot(planned.omega_dot_B)),
            0.003)
      << "the loaded plan's yaw torque differs from the empty one's here (0.0047 N m, 0.33 N of rotor differential) [N m]";
}

TEST(OnboardTorque, TheRateCouplingActsInRollAndPitchAndLeavesTheYawToTheYawLoop) {
  const VehicleParams v;
  const Eigen::Matrix3d J = v.withPayload(0.02).inertia;  // products of inertia from the payload at the gripper
  const Eigen::Vector3d kw(0.4, 0.4, 0.06);
  AttitudeCommand cmd;
  cmd.attitude_torque_B = Eigen::Vector3d(0.01, -0.02, 0.003);
  cmd.omega_ref_B = Eigen::Vector3d(0.2, -1.5, 0.8);
  cmd.omega_dot_ref_B = Eigen::Vector3d(-3.0, 1.0, -0.5);
  const Eigen::Vector3d delta(0.3, -0.05, 0.0);  // a roll and pitch rate error, none in yaw
  const Eigen::Vector3d w = cmd.omega_ref_B + delta;
  const Eigen::Vector3d tracked = onboardTorque(J, kw, cmd, cmd.omega_ref_B), off = onboardTorque(J, kw, cmd, w);
  // Lee et al.'s law in full, for comparison: its yaw row would add the coupling's 10-20 mN m.
  const Eigen::Vector3d full = cmd.attitude_torque_B + kw.cwiseProduct(cmd.omega_ref_B - w) + w.cross(J * w) +
                               J * (cmd.omega_dot_ref_B - w.cross(cmd.omega_ref_B));
  EXPECT_GT(std::abs(full.z() - off.z()), 0.01);
  EXPECT_NEAR(off.x(), full.x(), 1e-12);
  EXPECT_NEAR(off.y(), full.y(), 1e-12);
  // The yaw torque moves with the rate error only through the body's own gyroscopic term.
  EXPECT_NEAR(off.z() - tracked.z(), (w.cross(J * w) - cmd.omega_ref_B.cross(J * cmd.omega_ref_B)).z(), 1e-12);
  // Tracked exactly, the coupling is zero on every axis: the feed-forward is the plan's.
  EXPECT_TRUE(rateCouplingTorque(J, cmd.omega_ref_B, cmd.omega_ref_B).isZero(1e-15));
}

// A fast turn's pitch acceleration (110 rad/s^2, a departure's reversal) seen from a body 10 mrad off in
// roll: rotated in full it asks 1.1 rad/s^2 of yaw acceleration, 21 mN m of yaw torque (1.5 N a rotor at
// the yaw allocation's 71 N per N m) that the plan does not have. The feed-forward keeps the reference's yaw.
TEST(FeedForwardAcceleration, RotatesRollAndPitchAndKeepsTheReferencesYaw) {
  const Eigen::Vector3d w_dot_d(2.0, 110.0, -0.4);
  const Eigen::Matrix3d R_B_Bd = Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const Eigen::Vector3d rotated = R_B_Bd * w_dot_d, a = feedForwardAcceleration(R_B_Bd, w_dot_d);
  EXPECT_NEAR(rotated.z() - w_dot_d.z(), 1.1, 0.01) << "the leak, in full";
  EXPECT_NEAR(a.z(), w_dot_d.z(), 1e-12);
  EXPECT_NEAR(a.x(), rotated.x(), 1e-12);
  EXPECT_NEAR(a.y(), rotated.y(), 1e-12);
  // No attitude error: the reference's own acceleration.
  EXPECT_TRUE(feedForwardAcceleration(Eigen::Matrix3d::Identity(), w_dot_d).isApprox(w_dot_d, 1e-15));
}

TEST(OnboardController, AppliesItsOwnAttitudeGainNotTheBaseStations) {
  // Base station and vehicle are tuned independently: the command carries e_R, and the onboard loop
  // applies its own K_R. Two base stations that differ only in K_R give the same rotor forces onboard;
  // another onboard K_R gives other forces.
  const VehicleParams v;
  ControllerGains base_a, base_b, onboard_gains;
  base_b.kr *= 3.0;
  onboard_gains.kr = Eigen::Vector3d(1.5, 1.7, 0.1);
  MocapState s;
  s.position = Eigen::Vector3d(0.1, -0.2, 1.0);
  s.R_W_B = quad_grasp_planner::rotationFromRpy(0.1, -0.05, 0.3);
  FlatOutput ref;
  ref.position = Eigen::Vector3d(0, 0, 1);
  ref.yaw = 0.2;
  const AttitudeCommand a = BaseStationController(v, base_a).update(s, ref, 0.01);
  const AttitudeCommand b = BaseStationController(v, base_b).update(s, ref, 0.01);
  ASSERT_GT((a.attitude_torque_B - b.attitude_torque_B).norm(), 1e-3) << "the base stations' torques differ";
  OnboardParams params;
  params.motor_time_constant = 0.0;
  const Eigen::Quaterniond q(s.R_W_B);
  const auto forces = [&](const ControllerGains& g, const AttitudeCommand& cmd) {
    OnboardController onboard(v, g, params);
    onboard.update(0.998, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, v.gravity));
    onboard.commandReceived(1.0, cmd, q, 1.0);
    return onboard.update(1.0, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, v.gravity)).forces;
  };
  EXPECT_LT((forces(onboard_gains, a) - forces(onboard_gains, b)).norm(), 1e-12);
  EXPECT_GT((forces(onboard_gains, a) - forces(base_a, a)).norm(), 1e-3);
}

TEST(OnboardController, ACommandBeforeTheFirstImuSampleIsNotStale) {
  // Split across hosts, the first packets can beat the first IMU sample: the node then knows no time
  // yet and reports the receipt at 0. The command was computed from a pose measured at 5 s, so when the
  // IMU stream starts 10 ms later the loop tracks it instead of entering the failsafe.
  const VehicleParams v;
  OnboardController onboard(v, ControllerGains(), OnboardParams());
  AttitudeCommand cmd;
  cmd.thrust = v.mass * v.gravity;
  const double measured_at = 5.0;
  onboard.commandReceived(0.0, cmd, Eigen::Quaterniond::Identity(), measured_at);
  const OnboardOutput out = onboard.update(measured_at + 0.01, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, v.gravity));
  EXPECT_EQ(out.mode, OnboardMode::kTracking) << "command age " << out.command_age << " s";
  EXPECT_NEAR(out.command_age, 0.01, 1e-9);
  // And a link that then stays silent still ends in the failsafe after the timeout.
  const OnboardOutput later = onboard.update(measured_at + 0.5, Eigen::Vector3d::Zero(), Eigen::Vector3d(0, 0, v.gravity));
  EXPECT_EQ(later.mode, OnboardMode::kFailsafe);
}

TEST(ReferenceTrajectory, SmoothedSnapIsExactWhereConstantAndRampsAcrossAStep) {
  // x(t) = s(t) t^4 / 24 with snap s = 1 before t = 1 and 3 after, jerk continuous: sampled at 1 ms.
  std::vector<ReferenceSample> samples;
  for (int i = 0; i <= 2000; ++i) {
    const double t = 1e-3 * i;
    ReferenceSample r;
    r.time = t;
    const double d = std::max(0.0, t - 1.0);
    r.flat.jerk = Eigen::Vector3d(t + 2.0 * d, 0, 0);
    r.flat.snap = Eigen::Vector3d(t < 1.0 ? 1.0 : 3.0, 0, 0);
    r.flat.yaw_rate = 0.5 * t;
    r.flat.yaw_acceleration = 0.5;
    samples.push_back(r);
  }
  ReferenceTrajectory reference;
  ASSERT_EQ(reference.set(samples), "");
  const double h = 0.02;
  EXPECT_NEAR(reference.atSmoothed(0.5, h).snap.x(), 1.0, 1e-9);
  EXPECT_NEAR(reference.atSmoothed(1.5, h).snap.x(), 3.0, 1e-9);
  EXPECT_NEAR(reference.atSmoothed(1.0, h).snap.x(), 2.0, 1e-9);        // the mean at the step
  EXPECT_NEAR(reference.atSmoothed(1.0 + h / 2, h).snap.x(), 2.5, 1e-9);  // a linear ramp over 2 h
  EXPECT_NEAR(reference.atSmoothed(0.5, h).yaw_acceleration, 0.5, 1e-9);
  // Everything else is at(t)'s.
  EXPECT_EQ(reference.atSmoothed(1.3, h).jerk, reference.at(1.3).jerk);
  EXPECT_EQ(reference.atSmoothed(1.3, 0.0).snap, reference.at(1.3).snap);
}

INSTANTIATE_TEST_SUITE_P(Seeds, Seeded, ::testing::Values(1u, 2u, 3u, 4u, 5u));

}  // namespace
}  // namespace quad_se3_controller
