// BaseStation (the base_station node's decisions), driven through sim time without a master:
// hover where it first sees the vehicle, trajectory acceptance, the grasp instant, the closure gain
// schedule, stale motion capture, splices of re-plans in flight.
#include <gtest/gtest.h>

#include "quad_se3_controller/base_station.h"
#include "quad_se3_controller/onboard_controller.h"

namespace quad_se3_controller {
namespace {

const Eigen::Quaterniond kLevel = Eigen::Quaterniond::Identity();

// A straight line from `from` along +x at 1 m/s for `duration` s, sampled at 10 ms.
ReferenceTrajectory line(const Eigen::Vector3d& from, double duration) {
  std::vector<ReferenceSample> samples;
  for (int k = 0; k * 0.01 <= duration + 1e-12; ++k) {
    ReferenceSample s;
    s.time = 0.01 * k;
    s.flat.position = from + Eigen::Vector3d(s.time, 0, 0);
    s.flat.velocity = Eigen::Vector3d(1, 0, 0);
    samples.push_back(s);
  }
  ReferenceTrajectory t;
  EXPECT_EQ(t.set(samples), "");
  return t;
}

BaseStationParams params() {
  BaseStationParams p;
  p.payload_mass = 0.02;
  p.closure_gain_scale = 0.4;
  p.closure_soft_lead = 0.2;
  return p;
}

TEST(BaseStation, CommandsNothingBeforeTheFirstPoseThenHoldsHoverThere) {
  const VehicleParams v;
  BaseStation station(v, ControllerGains(), params());
  EXPECT_FALSE(station.update(1.0));
  EXPECT_EQ(station.trajectoryReceived(1.0, 0.0, line(Eigen::Vector3d::Zero(), 1.0), 0.5, 0.1), "no motion-capture pose yet");
  const Eigen::Vector3d p(1, 2, 3);
  const Eigen::Quaterniond yawed(Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()));
  double last_stamp = 0.0;
  for (int k = 0; k < 200; ++k) {
    last_stamp = 1.0 + 0.005 * k;
    ASSERT_TRUE(station.mocapReceived(last_stamp + 0.002, last_stamp, p, yawed));
  }
  ASSERT_TRUE(station.hold());
  EXPECT_TRUE(station.hold()->position.isApprox(p));
  EXPECT_NEAR(station.hold()->yaw, 0.7, 1e-12);
  const auto out = station.update(2.0);
  ASSERT_TRUE(out);
  EXPECT_FALSE(out->active);
  EXPECT_NEAR(out->command.thrust, v.mass * v.gravity, 1e-6) << "hover at the held point needs m g";
  EXPECT_LT(out->errors.position.norm(), 1e-9);
  EXPECT_DOUBLE_EQ(out->measurement_stamp, last_stamp) << "the last pose's capture stamp";
  EXPECT_EQ(station.update(2.01)->sequence, out->sequence + 1);
}

// Holding the target, the velocity filter's known acceleration is that of the loaded vehicle: a vehicle
// hovering still at the held point is estimated still, and commanded the loaded weight (with the empty
// mass the filter saw m_p g / m of phantom climb, and the vehicle hovered 10 mm off in the pipeline).
TEST(BaseStation, HoldingThePayloadTheStillVehicleIsEstimatedStill) {
  const VehicleParams v;
  BaseStation station(v, ControllerGains(), params());
  const Eigen::Vector3d p(1, 2, 3);
  ASSERT_TRUE(station.mocapReceived(1.0, 1.0, p, kLevel));
  ASSERT_TRUE(station.gripperStateReceived(true));
  std::optional<BaseStationOutput> out;
  for (int k = 1; k <= 800; ++k) {  // 4 s of poses at 200 Hz, control at 100 Hz
    const double t = 1.0 + 0.005 * k;
    ASSERT_TRUE(station.mocapReceived(t, t, p, kLevel));
    if (k % 2 == 0) out = station.update(t);
  }
  ASSERT_TRUE(out);
  EXPECT_LT(out->errors.velocity.norm(), 1e-4) << "velocity estimate of a still vehicle [m/s]";
  EXPECT_NEAR(out->command.thrust, (v.mass + params().payload_mass) * v.gravity, 1e-3) << "the loaded weight [N]";
}

TEST(BaseStation, IgnoresNonFinitePoses) {
  BaseStation station(VehicleParams(), ControllerGains(), params());
  EXPECT_FALSE(station.mocapReceived(1.0, 1.0, Eigen::Vector3d(NAN, 0, 0), kLevel));
  EXPECT_FALSE(station.mocapReceived(1.0, 1.0, Eigen::Vector3d::Zero(), Eigen::Quaterniond(0, 0, 0, 0)));
  EXPECT_FALSE(station.hold());
  EXPECT_FALSE(station.update(1.0));
}

TEST(BaseStation, StopsCommandingWhenMotionCaptureGoesStale) {
  BaseStationParams p = params();
  p.mocap_timeout = 0.1;
  BaseStation station(VehicleParams(), ControllerGains(), p);
  station.mocapReceived(1.0, 1.0, Eigen::Vector3d(0, 0, 1), kLevel);
  EXPECT_TRUE(station.update(1.05));
  EXPECT_FALSE(station.stale());
  EXPECT_FALSE(station.wentStale());
  EXPECT_FALSE(station.update(1.15)) << "the onboard failsafe must take over";
  EXPECT_TRUE(station.stale());
  EXPECT_TRUE(station.wentStale()) << "the tick where it went stale (the node warns once)";
  EXPECT_FALSE(station.update(1.16));
  EXPECT_FALSE(station.wentStale()) << "still stale, not again";
  station.mocapReceived(1.2, 1.2, Eigen::Vector3d(0, 0, 1), kLevel);
  EXPECT_TRUE(station.update(1.21));
  EXPECT_FALSE(station.stale());
  EXPECT_FALSE(station.wentStale());
}

TEST(BaseStation, RefusesATrajectoryStartingAwayFromTheVehicleAndKeepsHolding) {
  BaseStation station(VehicleParams(), ControllerGains(), params());
  station.mocapReceived(1.0, 1.0, Eigen::Vector3d(0, 0, 1), kLevel);
  const std::string why = station.trajectoryReceived(1.0, 2.0, line(Eigen::Vector3d(1, 0, 1), 1.0), 0.5, 0.1);
  EXPECT_NE(why.find("starts 1.0"), std::string::npos) << why;
  EXPECT_NE(why.find("limit 0.5"), std::string::npos) << why;
  EXPECT_FALSE(station.gripperActionTime());
  EXPECT_FALSE(station.update(2.5)->active);
  EXPECT_EQ(station.trajectoryReceived(1.0, 2.0, line(Eigen::Vector3d(0.2, 0, 1), 1.0), 0.5, 0.1), "");
}

TEST(BaseStation, TracksFromTheStartInstantAndClosesTheGripperAtTheGraspInstant) {
  BaseStationParams p = params();
  p.mocap_timeout = 10.0;
  BaseStation station(VehicleParams(), ControllerGains(), p);
  station.mocapReceived(1.0, 1.0, Eigen::Vector3d(0, 0, 1), kLevel);
  ASSERT_EQ(station.trajectoryReceived(1.0, 3.0, line(Eigen::Vector3d(0, 0, 1), 2.0), 0.8, 0.2), "");
  ASSERT_TRUE(station.gripperActionTime());
  EXPECT_DOUBLE_EQ(*station.gripperActionTime(), 3.8);
  EXPECT_FALSE(station.update(2.9)->active) << "before its start the trajectory's first point is held";
  const auto during = station.update(3.5);
  EXPECT_TRUE(during->active);
  EXPECT_NEAR(during->reference.time, 0.5, 1e-12);
  EXPECT_NEAR(during->reference.flat.position.x(), 0.5, 1e-9);
  EXPECT_FALSE(station.takeGripperAction(3.79));
  EXPECT_EQ(station.takeGripperAction(3.8), GripperAction::kClose);
  EXPECT_FALSE(station.takeGripperAction(3.9)) << "once";
  // Holding, the next trajectory's grasp instant opens the gripper (a place), and the payload is modelled.
  EXPECT_TRUE(station.gripperStateReceived(true));
  EXPECT_FALSE(station.gripperStateReceived(true));
  EXPECT_DOUBLE_EQ(station.payloadModel(), 0.02);
  for (int k = 0; k <= 100; ++k) station.mocapReceived(5.0 + 0.01 * k, 5.0 + 0.01 * k, Eigen::Vector3d(2, 0, 1), kLevel);
  ASSERT_EQ(station.trajectoryReceived(6.0, 0.0, line(Eigen::Vector3d(2, 0, 1), 1.0), 0.5, 0.1), "");
  EXPECT_DOUBLE_EQ(*station.gripperActionTime(), 6.5) << "a zero start means: on receipt";
  EXPECT_EQ(station.takeGripperAction(6.6), GripperAction::kOpen);
  EXPECT_DOUBLE_EQ(station.payloadModel(), 0.0) << "released with the opening, not the gripper's report";
  EXPECT_FALSE(station.gripperStateReceived(false)) << "nothing left to change";
}

// A place: the payload leaves the commands that act from one motor time constant before the release on
// (the rotors take its moment off with that lag), the gripper's opening releases the model at once,
// and a report of "holding" captured before the opening (in flight meanwhile) does not load it again.
TEST(BaseStation, APlaceLeavesThePayloadOutOfTheCommandsOneMotorLagBeforeTheRelease) {
  BaseStationParams p = params();
  p.mocap_timeout = 10.0;
  p.reference_lead = 0.011;
  p.motor_time_constant = 0.02;
  BaseStation station(VehicleParams(), ControllerGains(), p);
  ASSERT_TRUE(station.mocapReceived(1.0, 1.0, Eigen::Vector3d(0, 0, 1), kLevel));
  ASSERT_TRUE(station.gripperStateReceived(true, 1.0));
  ASSERT_EQ(station.trajectoryReceived(1.0, 0.0, line(Eigen::Vector3d(0, 0, 1), 1.0), 0.5, 0.1), "");
  ASSERT_DOUBLE_EQ(*station.gripperActionTime(), 1.5);
  // Commands act over [t + 0.011, t + 0.021]: the nearest to 1.5 - 0.02 s, the tick at 1.47, is the first
  // to leave the payload out.
  for (int k = 1; k <= 60; ++k) {
    const double t = 1.0 + 0.01 * k;
    station.mocapReceived(t, t, Eigen::Vector3d(0.01 * k, 0, 1), kLevel);
    if (station.gripperActionDue(t)) {
      EXPECT_NEAR(t, 1.5, 1e-9);
      EXPECT_EQ(station.takeGripperAction(t), GripperAction::kOpen);
      EXPECT_DOUBLE_EQ(station.payloadModel(), 0.0) << "the opening releases the model";
      EXPECT_FALSE(station.gripperStateReceived(true, 1.495)) << "a report captured before the opening";
      EXPECT_FALSE(station.gripperStateReceived(true, 1.5)) << "a report captured at the opening";
      EXPECT_FALSE(station.gripperStateReceived(false, 1.505));
    }
    const auto out = station.update(t);
    ASSERT_TRUE(out);
    EXPECT_DOUBLE_EQ(out->command.payload_mass, t < 1.465 ? 0.02 : 0.0) << "t = " << t;
  }
  EXPECT_DOUBLE_EQ(station.payloadModel(), 0.0);
  // The next pick loads it once the gripper reports holding.
  EXPECT_TRUE(station.gripperStateReceived(true, 1.7));
  EXPECT_DOUBLE_EQ(station.payloadModel(), 0.02);
}

// In lockstep the station asks the simulator for its instants: the control ticks on the rate's grid of
// sim time, and the gripper's instant between two of them.
TEST(BaseStation, InLockstepRunsItsTicksOnTheRatesGridAndTheGripperAtItsInstant) {
  BaseStationParams p = params();
  p.rate = 100.0;
  p.mocap_timeout = 10.0;
  BaseStation station(VehicleParams(), ControllerGains(), p);
  EXPECT_TRUE(station.controlTickDue(0.0));
  EXPECT_NEAR(station.nextInstant(), 0.01, 1e-12);
  EXPECT_FALSE(station.controlTickDue(0.004)) << "between two ticks";
  EXPECT_TRUE(station.controlTickDue(0.0101)) << "late: it runs, and the grid stays the rate's";
  EXPECT_NEAR(station.nextInstant(), 0.02, 1e-12);
  station.mocapReceived(0.01, 0.01, Eigen::Vector3d(0, 0, 1), kLevel);
  ASSERT_EQ(station.trajectoryReceived(0.01, 0.5, line(Eigen::Vector3d(0, 0, 1), 1.0), 0.0151, 0.1), "");
  // Grasp at 0.5 + 0.0151 s: due before the tick at 0.52, after the one at 0.51.
  for (double t = 0.02; t < 0.5101; t += 0.01) EXPECT_TRUE(station.controlTickDue(t)) << t;
  EXPECT_NEAR(station.nextInstant(), 0.5151, 1e-9) << "the gripper's instant comes before the next tick";
  EXPECT_FALSE(station.gripperActionDue(0.515));
  EXPECT_TRUE(station.gripperActionDue(0.5151));
  EXPECT_EQ(station.takeGripperAction(0.5151), GripperAction::kClose);
  EXPECT_NEAR(station.nextInstant(), 0.52, 1e-9) << "taken: the next tick again";
}

// A station that saw the vehicle at (0, 0, 1) at t = 1 s and tracks a 3 s line along +x from t = 2 s
// (grasp at +2 s), motion capture never stale: where the splice tests start.
BaseStation trackingALine(BaseStationParams p) {
  p.mocap_timeout = 10.0;
  BaseStation station(VehicleParams(), ControllerGains(), p);
  station.mocapReceived(1.0, 1.0, Eigen::Vector3d(0, 0, 1), kLevel);
  EXPECT_EQ(station.trajectoryReceived(1.0, 2.0, line(Eigen::Vector3d(0, 0, 1), 3.0), 2.0, 0.2), "");
  return station;
}

// A vertical pull-up (jerk 50 m/s^3) flown exactly, poses 8 ms old on arrival at 200 Hz, commands acting
// 11 ms after they are sent: the velocity filter's known acceleration is the thrust that acted at each
// pose's capture, so the velocity it estimates for the acting instant is the reference's. (With the last
// thrust sent, 19 ms ahead of the capture on the ramp, the filter saw ~1 m/s^2 of phantom climb, and the
// vertical channel lagged the reference.)
TEST(BaseStation, InAPullUpTheVelocityFilterTakesTheThrustThatActedAtEachCapture) {
  const VehicleParams vehicle;
  const double jerk = 50.0, t0 = 2.0, lag = 0.008;
  const auto truth = [&](double t) {  // z(t), its velocity and acceleration along the reference
    const double u = std::max(0.0, t - t0);
    return Eigen::Vector3d(1.0 + jerk * u * u * u / 6.0, jerk * u * u / 2.0, jerk * u);
  };
  std::vector<ReferenceSample> samples;
  for (int k = 0; k <= 400; ++k) {
    ReferenceSample r;
    r.time = 0.001 * k;
    const Eigen::Vector3d z = truth(t0 + r.time);
    r.flat.position = Eigen::Vector3d(0, 0, z(0));
    r.flat.velocity = Eigen::Vector3d(0, 0, z(1));
    r.flat.acceleration = Eigen::Vector3d(0, 0, z(2));
    r.flat.jerk = Eigen::Vector3d(0, 0, jerk);
    samples.push_back(r);
  }
  ReferenceTrajectory pull_up;
  ASSERT_EQ(pull_up.set(samples), "");
  BaseStationParams p = params();
  p.reference_lead = 0.011;
  BaseStation station(vehicle, ControllerGains(), p);
  double worst = 0.0;
  for (int k = 0; k <= 470; ++k) {  // 5 ms steps from t = 0 to 2.35 s (the reference ends at 2.4)
    const double now = 0.005 * k;
    if (now - lag >= 0.0) {
      station.mocapReceived(now, now - lag, Eigen::Vector3d(0, 0, truth(now - lag)(0)), kLevel);
    }
    if (k == 100) ASSERT_EQ(station.trajectoryReceived(now, t0, pull_up, 1.0, 0.1), "");
    if (k % 2 == 0 && now > 0.1) {
      const auto out = station.update(now);
      ASSERT_TRUE(out);
      if (now >= t0 + 0.15) worst = std::max(worst, std::abs(out->errors.velocity.z()));
    }
  }
  EXPECT_LT(worst, 0.01) << "m/s, at the acting instant, over the ramp's last 0.2 s";
}

// A re-plan in flight: a trajectory starting within the tracked one, where the tracked reference is then.
TEST(BaseStation, SwapsToASpliceAtItsInstantWithoutAStepAndReArmsTheGripper) {
  BaseStationParams p = params();
  p.reference_lead = 0.011;
  BaseStation station = trackingALine(p);
  // At t = 3.2 s the tracked line is at x = 1.2: the re-plan starts there and grasps 1.5 s later.
  ReferenceTrajectory replan = line(Eigen::Vector3d(1.2, 0, 1), 2.5);
  // At its first instant (within round-off) a trajectory is its first sample, moving: not a held point.
  for (double t : {0.0, -1e-12}) {
    EXPECT_NEAR(replan.at(t).velocity.x(), 1.0, 1e-12) << t;
    EXPECT_EQ(replan.at(-0.01).velocity.x(), 0.0) << "before its start: held still";
  }
  ASSERT_EQ(station.trajectoryReceived(3.1, 3.2, replan, 1.5, 0.2), "");
  EXPECT_TRUE(station.splicePending());
  EXPECT_EQ(station.splices(), 1);
  EXPECT_DOUBLE_EQ(*station.gripperActionTime(), 4.7) << "re-armed for the new grasp instant";
  EXPECT_DOUBLE_EQ(station.trajectoryStart(), 3.2);
  // Before the instant the old plan is flown; the reference runs on through the swap without a step.
  const auto before = station.update(3.18);
  EXPECT_NEAR(before->reference.flat.position.x(), 1.18 + 0.011, 1e-9);
  const auto after = station.update(3.19);  // the reference instant 3.201 s has passed the splice
  EXPECT_FALSE(station.splicePending());
  EXPECT_NEAR(after->reference.time, 3.19 + 0.011 - 3.2, 1e-12);
  EXPECT_NEAR(after->reference.flat.position.x(), 1.19 + 0.011, 1e-9);
  EXPECT_FALSE(station.takeGripperAction(3.8)) << "the old grasp instant is gone";
  EXPECT_EQ(station.takeGripperAction(4.7), GripperAction::kClose);
}

TEST(BaseStation, ASpliceOfAWaitingSpliceChainsOnIt) {
  BaseStationParams p = params();
  BaseStation station = trackingALine(p);
  // A: from 3.2 s, along +x at 1 m/s but 0.9 mm off in y (within the limits); then B, received before A's
  // instant, from 3.3 s. B must start on A (where the reference will be then), not on the tracked line.
  ReferenceTrajectory a = line(Eigen::Vector3d(1.2, 0.0009, 1), 2.5);
  ASSERT_EQ(station.trajectoryReceived(3.1, 3.2, a, 1.5, 0.2), "");
  const std::string refused = station.trajectoryReceived(3.15, 3.3, line(Eigen::Vector3d(1.3, -0.0005, 1), 2.0), 1.2, 0.2);
  EXPECT_NE(refused.find("jumps 1.4 mm"), std::string::npos) << "0.5 mm from the tracked line, 1.4 mm from A: " << refused;
  ReferenceTrajectory b_on_a = line(Eigen::Vector3d(1.3, 0.0009, 1), 2.0);
  ASSERT_EQ(station.trajectoryReceived(3.15, 3.3, b_on_a, 1.2, 0.2), "");
  EXPECT_DOUBLE_EQ(*station.gripperActionTime(), 4.5) << "armed for the last splice's grasp";
  EXPECT_NEAR(station.update(3.25)->reference.flat.position.y(), 0.0009, 1e-9) << "A flies from 3.2 s";
  EXPECT_NEAR(station.update(3.35)->reference.flat.position.x(), 1.35, 1e-9) << "then B from 3.3 s";
}

// A departure re-planned as a leg of its own (no closure) waits for its instant after the closure: the
// grasp of the plan flown before it stays armed, and the leg arms nothing.
TEST(BaseStation, ADepartureLegWaitingForItsInstantKeepsTheGraspArmed) {
  BaseStation station = trackingALine(params());
  ASSERT_EQ(station.trajectoryReceived(3.5, 4.3, line(Eigen::Vector3d(2.3, 0, 1), 1.0), 0.0, 0.0), "");
  EXPECT_TRUE(station.splicePending());
  ASSERT_TRUE(station.gripperActionTime());
  EXPECT_DOUBLE_EQ(*station.gripperActionTime(), 4.0) << "the tracked plan's grasp";
  EXPECT_EQ(station.takeGripperAction(4.0), GripperAction::kClose);
  station.update(4.35);  // the leg is flown
  EXPECT_FALSE(station.splicePending());
  EXPECT_FALSE(station.gripperActionTime()) << "a leg without a closure arms no gripper action";
}

TEST(BaseStation, TheSnapAcrossASpliceIsARampNotAStep) {
  BaseStationParams p = params();
  p.snap_smoothing = 0.02;
  BaseStation station = trackingALine(p);
  // From t = 3.2 s a plan with the same position, velocity, acceleration (0) and jerk (0) whose snap is
  // c = 5 m/s^4 along y: the planned snap steps from 0 to c at the splice.
  const double c = 5.0;
  std::vector<ReferenceSample> samples;
  for (int k = 0; k <= 200; ++k) {
    ReferenceSample r;
    r.time = 0.01 * k;
    const double t = r.time;
    r.flat.position = Eigen::Vector3d(1.2 + t, c * t * t * t * t / 24, 1);
    r.flat.velocity = Eigen::Vector3d(1, c * t * t * t / 6, 0);
    r.flat.acceleration = Eigen::Vector3d(0, c * t * t / 2, 0);
    r.flat.jerk = Eigen::Vector3d(0, c * t, 0);
    r.flat.snap = Eigen::Vector3d(0, c, 0);
    samples.push_back(r);
  }
  ReferenceTrajectory snapping;
  ASSERT_EQ(snapping.set(samples), "");
  ASSERT_EQ(station.trajectoryReceived(3.0, 3.2, snapping, 1.5, 0.2), "");
  // Central differences of jerk over +-20 ms, across the splice: a ramp from 0 (20 ms before) to c
  // (20 ms after), c / 2 at the splice, with the pending plan seen before it takes over.
  const auto snap_at = [&](double t) { return station.update(t - p.reference_lead)->reference.flat.snap.y(); };
  EXPECT_NEAR(snap_at(3.17), 0.0, 1e-9);
  EXPECT_NEAR(snap_at(3.19), c / 4, 1e-6);
  EXPECT_NEAR(snap_at(3.2), c / 2, 1e-6);
  EXPECT_NEAR(snap_at(3.21), 3 * c / 4, 1e-6);
  EXPECT_NEAR(snap_at(3.23), c, 1e-6);
}

// The vehicle exactly on a fast turn (a horizontal circle, 4 rad/s: z_B turns at about 2 rad/s), its poses
// 8 ms old on arrival and the commands acting 11 ms after they are sent: the body rates the command asks
// for are the reference's at the acting instant, as nothing is off. Projected on the measured z_B (19 ms
// old), the thrust looked like an acceleration error of 0.4 m/s^2, and the jerk and snap corrections it
// fed asked for 0.2 rad/s more than the reference.
TEST(BaseStation, OnTheReferenceInAFastTurnTheCommandedRatesAreTheReferencesAtTheActingInstant) {
  namespace qgp = quad_grasp_planner;
  const VehicleParams vehicle;
  const double omega = 4.0, radius = 0.4, t0 = 2.0;
  std::vector<ReferenceSample> samples;
  for (int k = 0; k <= 400; ++k) {
    ReferenceSample r;
    r.time = 0.01 * k;
    const double a = omega * r.time, w2 = omega * omega;
    const Eigen::Vector3d u(std::cos(a), std::sin(a), 0.0), v(-std::sin(a), std::cos(a), 0.0);
    r.flat.position = Eigen::Vector3d(0, 0, 1) + radius * u;
    r.flat.velocity = radius * omega * v;
    r.flat.acceleration = -radius * w2 * u;
    r.flat.jerk = -radius * w2 * omega * v;
    r.flat.snap = radius * w2 * w2 * u;
    samples.push_back(r);
  }
  ReferenceTrajectory circle;
  ASSERT_EQ(circle.set(samples), "");
  BaseStationParams p = params();
  p.reference_lead = 0.011;
  p.mocap_timeout = 10.0;
  p.snap_smoothing = 0.0;
  BaseStation station(vehicle, ControllerGains(), p);
  const auto truth = [&](double t) {
    qgp::VehicleState s;
    EXPECT_EQ(qgp::flatToState(vehicle, circle.at(std::max(0.0, t - t0)), &s), qgp::FlatMapStatus::kOk);
    return s;
  };
  const auto pose = [&](double capture) {
    const qgp::VehicleState s = truth(capture);
    station.mocapReceived(capture + 0.008, capture, s.position, Eigen::Quaterniond(s.R_W_B));
  };
  pose(1.0);
  ASSERT_EQ(station.trajectoryReceived(1.0, t0, circle, 3.5, 0.2), "");
  std::optional<BaseStationOutput> out;
  double now = 1.0;
  for (int k = 1; k <= 500; ++k) {  // 2.5 s: poses at 200 Hz, commands at 100 Hz
    now = 1.0 + 0.005 * k;
    pose(now - 0.008);
    if (k % 2 == 0) out = station.update(now);
  }
  ASSERT_TRUE(out && out->active);
  const double acting = now + p.reference_lead;
  const qgp::VehicleState ref = truth(acting);
  EXPECT_LT(out->errors.position.norm(), 1e-3);
  EXPECT_LT(out->errors.velocity.norm(), 0.02);
  EXPECT_LT(Eigen::AngleAxisd(Eigen::Matrix3d(out->command.R_W_Bd.transpose() * ref.R_W_B)).angle(), 0.005);
  // The command's rates, in the body frame of the acting instant (the vehicle's, on the reference).
  EXPECT_GT(ref.omega_B.norm(), 1.5);
  EXPECT_LT((out->command.omega_ref_B - ref.omega_B).norm(), 0.03)
      << out->command.omega_ref_B.transpose() << " against " << ref.omega_B.transpose();
  // And the rate of the angular acceleration over the period to the next command, the plan's: the onboard
  // loop's extrapolation of this command's angular acceleration ends on the next one's.
  const double period = 1.0 / p.rate;
  const Eigen::Vector3d rate = (truth(acting + period).omega_dot_B - ref.omega_dot_B) / period;
  EXPECT_GT(rate.norm(), 10.0);
  EXPECT_LT((out->command.omega_ddot_ref_B - rate).norm(), 0.02 * rate.norm())
      << out->command.omega_ddot_ref_B.transpose() << " against " << rate.transpose();
}

TEST(BaseStation, RefusesASpliceThatJumpsOrComesTooLateAndKeepsItsPlan) {
  BaseStationParams p = params();
  BaseStation station = trackingALine(p);
  // 2 mm off the tracked reference at its instant.
  const std::string jump = station.trajectoryReceived(3.1, 3.2, line(Eigen::Vector3d(1.202, 0, 1), 2.5), 1.5, 0.2);
  EXPECT_NE(jump.find("jumps 2.0"), std::string::npos) << jump;
  // Where the reference is, at 1 m/s, but starting at 1.05 m/s.
  ReferenceTrajectory fast = line(Eigen::Vector3d(1.2, 0, 1), 2.5);
  std::vector<ReferenceSample> samples;
  for (double t = 0.0; t <= 2.5 + 1e-12; t += 0.01) {
    ReferenceSample s;
    s.time = t;
    s.flat.position = Eigen::Vector3d(1.2 + 1.05 * t, 0, 1);
    s.flat.velocity = Eigen::Vector3d(1.05, 0, 0);
    samples.push_back(s);
  }
  ASSERT_EQ(fast.set(samples), "");
  EXPECT_NE(station.trajectoryReceived(3.1, 3.2, fast, 1.5, 0.2).find("and 5.0 cm/s"), std::string::npos);
  // Its instant has passed by the time it arrives: dropped, not flown.
  const std::string late = station.trajectoryReceived(3.25, 3.2, line(Eigen::Vector3d(1.2, 0, 1), 2.5), 1.5, 0.2);
  EXPECT_NE(late.find("has passed"), std::string::npos) << late;
  EXPECT_FALSE(station.splicePending());
  EXPECT_EQ(station.splices(), 0);
  EXPECT_DOUBLE_EQ(*station.gripperActionTime(), 4.0) << "the old plan's grasp instant stands";
  EXPECT_NEAR(station.update(3.5)->reference.flat.position.x(), 1.5, 1e-9);
}

TEST(BaseStation, ClosureGainScaleRampsSmoothlyToTheClosureScaleAndBack) {
  const double t_g = 2.0, T_g = 0.3, lead = 0.2, scale = 0.4;
  EXPECT_DOUBLE_EQ(closureGainScale(1.0, t_g, T_g, lead, scale), 1.0);
  EXPECT_DOUBLE_EQ(closureGainScale(t_g - lead, t_g, T_g, lead, scale), 1.0);
  EXPECT_NEAR(closureGainScale(t_g - lead / 2, t_g, T_g, lead, scale), 1.0 + (scale - 1.0) * 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(closureGainScale(t_g, t_g, T_g, lead, scale), scale);
  EXPECT_DOUBLE_EQ(closureGainScale(t_g + T_g, t_g, T_g, lead, scale), scale);
  EXPECT_DOUBLE_EQ(closureGainScale(t_g + T_g + 0.01, t_g, T_g, lead, scale), 1.0);
  EXPECT_DOUBLE_EQ(closureGainScale(t_g - 0.01, t_g, T_g, 0.0, scale), 1.0) << "no lead: a step at t_g";
  EXPECT_DOUBLE_EQ(closureGainScale(t_g, t_g, T_g, 0.0, scale), scale);
  EXPECT_DOUBLE_EQ(closureGainScale(t_g, t_g, 0.0, lead, scale), 1.0) << "no closure, no softening";
  // Monotone over the ramp.
  double last = 1.0;
  for (double t = t_g - lead; t <= t_g; t += 0.01) {
    const double s = closureGainScale(t, t_g, T_g, lead, scale);
    EXPECT_LE(s, last + 1e-12);
    last = s;
  }
}

TEST(BaseStationParams, ValidateNamesTheBadParameter) {
  EXPECT_EQ(BaseStationParams().validate(), "");
  BaseStationParams p;
  p.rate = 0.0;
  EXPECT_NE(p.validate().find("rate"), std::string::npos);
  p = BaseStationParams();
  p.closure_gain_scale = 1.5;
  EXPECT_NE(p.validate().find("closure_gain_scale"), std::string::npos);
  p = BaseStationParams();
  p.velocity_filter_beta = 2.0;
  EXPECT_NE(p.validate().find("velocity_filter_beta"), std::string::npos);
}

}  // namespace
}  // namespace quad_se3_controller

namespace quad_se3_controller {
namespace {

TEST(OnboardParams, ValidateNamesTheBadParameter) {
  EXPECT_EQ(OnboardParams().validate(), "");
  OnboardParams p;
  p.command_timeout = 0.0;
  EXPECT_NE(p.validate().find("command_timeout"), std::string::npos);
  p = OnboardParams();
  p.motor_time_constant = -0.01;
  EXPECT_NE(p.validate().find("believed_motor_time_constant"), std::string::npos);
}


// The target feedback's weight: none before the lead, all of it during the closure, none after the
// lead that follows it; its derivatives are those of the weight (central differences).
TEST(TargetFeedback, TheWeightRisesAndFallsSmoothlyWithItsDerivatives) {
  const double tg = 3.0, tgd = 0.1, lead = 1.5;
  double d[3];
  EXPECT_EQ(targetFeedbackWeight(tg - lead - 0.01, tg, tgd, lead, d), 0.0);
  EXPECT_EQ(targetFeedbackWeight(tg + 0.05, tg, tgd, lead, d), 1.0);
  EXPECT_EQ(targetFeedbackWeight(tg + tgd + lead + 0.01, tg, tgd, lead, d), 0.0);
  EXPECT_EQ(targetFeedbackWeight(tg, tg, tgd, 0.0, d), 0.0) << "lead 0: off";
  const double h = 1e-4;
  for (const double t : {2.0, 2.6, 2.99, 3.3, 4.0}) {
    SCOPED_TRACE(t);
    double dm[3], dp[3];
    const double wm = targetFeedbackWeight(t - h, tg, tgd, lead, dm), wp = targetFeedbackWeight(t + h, tg, tgd, lead, dp);
    targetFeedbackWeight(t, tg, tgd, lead, d);
    EXPECT_NEAR(d[0], (wp - wm) / (2 * h), 1e-5);
    EXPECT_NEAR(d[1], (dp[0] - dm[0]) / (2 * h), 1e-4);
    EXPECT_NEAR(d[2], (dp[1] - dm[1]) / (2 * h), 1e-3);
  }
}

// A vehicle flying the line with a grasp at t = 2 s (trajectory time), the plan's target 3 cm from where
// the estimate sees it: the reference is the plan alone before the lead, the plan plus the predicted miss
// during the closure, and a splice of the same line inside the lead window changes the reference by no
// more than a tick's worth of its motion.
TEST(TargetFeedback, TheClosureReferenceIsShiftedByThePredictedMissAndASpliceKeepsItContinuous) {
  const VehicleParams v;
  BaseStationParams p = params();
  p.target_feedback_lead = 1.0;
  p.max_target_correction = 0.05;
  BaseStation station(v, ControllerGains(), p);
  const Eigen::Vector3d start(0, 0, 1);
  ASSERT_TRUE(station.mocapReceived(1.0, 1.0, start, kLevel));
  PlannedTarget target;
  target.position_at_grasp = start + Eigen::Vector3d(2.0, 0, -0.7);  // the line's point at t = 2 s, 0.7 m below
  target.velocity = Eigen::Vector3d(1, 0, 0);
  ASSERT_EQ(station.trajectoryReceived(1.0, 1.0, line(start, 4.0), 2.0, 0.1, target), "");
  const Eigen::Vector3d miss(0, 0.03, 0);
  const auto reference = [&](double t) {
    ASSERT_TRUE(station.mocapReceived(t, t, start + Eigen::Vector3d(t - 1.0, 0, 0), kLevel));
    // The estimate: the target 3 cm off the plan's path, moving as planned.
    ASSERT_TRUE(station.targetEstimateReceived(t, target.position_at_grasp + miss + target.velocity * (t - 3.0), target.velocity));
  };
  double last_y = 0.0;
  for (int k = 0; k <= 250; ++k) {
    const double t = 1.0 + 0.01 * k;
    reference(t);
    if (k == 160) {
      // A splice at t = 2.7 s (inside the lead window), the same line from there with its target 1 cm closer.
      PlannedTarget closer = target;
      closer.position_at_grasp += Eigen::Vector3d(0, 0.02, 0);
      ReferenceTrajectory rest;
      std::vector<ReferenceSample> samples;
      for (int i = 0; i * 0.01 <= 2.0; ++i) {
        ReferenceSample s;
        s.time = 0.01 * i;
        s.flat.position = start + Eigen::Vector3d(1.7 + s.time, 0, 0);
        s.flat.velocity = Eigen::Vector3d(1, 0, 0);
        samples.push_back(s);
      }
      ASSERT_EQ(rest.set(samples), "");
      ASSERT_EQ(station.trajectoryReceived(t, 2.7, rest, 0.3, 0.1, closer), "");
    }
    const auto out = station.update(t);
    ASSERT_TRUE(out);
    const double y = out->reference.flat.position.y();
    EXPECT_LT(std::abs(y - last_y), 2e-3) << "t = " << t << ": the reference steps";
    last_y = y;
    if (t < 2.0 - 1e-9) {
      EXPECT_NEAR(y, 0.0, 1e-12) << "before the lead: the plan alone (t = " << t << ")";
    }
    if (t > 3.02 && t < 3.09) {
      // During the closure: the new plan's miss (1 cm), the splice's carried-over part gone at t_g.
      EXPECT_NEAR(y, 0.01, 1e-3) << "t = " << t;
    }
  }
}

}  // namespace
}  // namespace quad_se3_controller
