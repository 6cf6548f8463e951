// Closed loop of the three cores without ROS: the planner's trajectory, the split SE(3) controller and
// the simulator's physics. Ideal sensors and link (the noisy, delayed pipeline is the rostests' job).
#include <gtest/gtest.h>

#include "quad_grasp_planner/geometry.h"
#include "quad_grasp_planner/grasp_planner.h"
#include "quad_se3_controller/onboard_controller.h"
#include "quad_se3_controller/reference_trajectory.h"
#include "quad_se3_controller/se3_controller.h"
#include "quad_sim_ode/quadrotor_sim.h"
#include "quad_sim_ode/ros_conversions.h"

namespace {

namespace qgp = quad_grasp_planner;
namespace qsc = quad_se3_controller;
namespace qs = quad_sim_ode;

qs::SimParams simFrom(const qgp::VehicleParams& v, double motor_time_constant) {
  qs::SimParams p = qs::simParamsFrom(v);
  p.motor_time_constant = motor_time_constant;
  return p;
}

// Flies `reference(t)` for `duration` s: base station at 100 Hz on the true pose, onboard at 500 Hz on
// the true rates, physics at 1 kHz. Calls observe(t, sim) after every physics step. From link_lost_at
// on (when >= 0) no command reaches the onboard loop.
template <typename Reference, typename Observer>
void fly(const qgp::VehicleParams& v, qs::QuadrotorSim* sim, Reference reference, double duration,
         Observer observe, double payload_mass = 0.0, double attach_at = -1.0, double link_lost_at = -1.0) {
  const qsc::ControllerGains gains;
  qsc::BaseStationController base(v, gains);
  base.setPayload(attach_at < 0.0 ? payload_mass : 0.0);
  qsc::OnboardParams onboard_params;
  onboard_params.motor_time_constant = sim->params().motor_time_constant;
  qsc::OnboardController onboard(v, gains, onboard_params);
  qsc::AttitudeCommand cmd;
  Eigen::Vector3d imu_velocity = sim->state().velocity;
  double imu_time = 0.0;
  for (int k = 0; k < static_cast<int>(duration * 1000); ++k) {
    const double t = k * 1e-3;
    if (attach_at >= 0.0 && std::abs(t - attach_at) < 5e-4) {
      sim->attachPayload(payload_mass);
      base.setPayload(payload_mass);
    }
    const qs::SimState& s = sim->state();
    if (k % 10 == 0 && (link_lost_at < 0.0 || t < link_lost_at)) {
      qsc::MocapState m;
      m.position = s.position;
      m.velocity = s.velocity;
      m.R_W_B = s.attitude.toRotationMatrix();
      cmd = base.update(m, reference(t), 0.01);
      onboard.commandReceived(t, cmd, s.attitude, t);
    }
    if (k % 2 == 0) {
      // The accelerometer reads the mean specific force since its last sample (as quad_sim's does): a
      // touchdown's velocity step shows in it.
      const Eigen::Vector3d mean_acceleration =
          k > 0 ? ((s.velocity - imu_velocity) / (t - imu_time)).eval() : sim->acceleration();
      imu_velocity = s.velocity;
      imu_time = t;
      const Eigen::Vector3d f = s.attitude.inverse() * (mean_acceleration + v.gravity * Eigen::Vector3d::UnitZ());
      const qsc::OnboardOutput o = onboard.update(t, s.omega_B, f);
      sim->setRotorCommand(o.forces);
    }
    sim->step(1e-3);
    observe(t + 1e-3, *sim);
  }
}

TEST(ClosedLoop, RecoversFrom170DegreesOfAttitudeError) {
  const qgp::VehicleParams v;
  qs::QuadrotorSim sim(simFrom(v, 0.02));
  qs::SimState s;
  s.position = Eigen::Vector3d(0, 0, 20);
  s.attitude = Eigen::Quaterniond(Eigen::AngleAxisd(170.0 * M_PI / 180.0, Eigen::Vector3d(1, 1, 0).normalized()));
  s.rotor_forces.setConstant(v.mass * v.gravity / 4);
  sim.reset(s);
  qgp::FlatOutput hover;
  hover.position = s.position;
  double final_tilt = M_PI;
  fly(v, &sim, [&](double) { return hover; }, 8.0, [&](double, const qs::QuadrotorSim& q) {
    final_tilt = std::acos(std::clamp((q.state().attitude * Eigen::Vector3d::UnitZ()).z(), -1.0, 1.0));
  });
  EXPECT_LT(final_tilt, 0.02) << "tilt after 8 s [rad]";
  EXPECT_LT((sim.state().position - hover.position).norm(), 0.1);
  EXPECT_LT(sim.state().omega_B.norm(), 0.05);
}

TEST(ClosedLoop, HoverStepSettles) {
  const qgp::VehicleParams v;
  qs::QuadrotorSim sim(simFrom(v, 0.02));
  sim.resetHover(Eigen::Vector3d(0.3, -0.2, 2.8), 0.4);
  qgp::FlatOutput hover;
  hover.position = Eigen::Vector3d(0, 0, 3);
  hover.yaw = 0.2;
  fly(v, &sim, [&](double) { return hover; }, 6.0, [](double, const qs::QuadrotorSim&) {});
  EXPECT_LT((sim.state().position - hover.position).norm(), 0.01);
}

TEST(ClosedLoop, HeldPayloadIsCompensated) {
  const qgp::VehicleParams v;
  for (double model : {0.05, 0.0}) {
    qs::QuadrotorSim sim(simFrom(v, 0.02));
    sim.resetHover(Eigen::Vector3d(0, 0, 3), 0.3);
    sim.attachPayload(0.05);
    const qgp::FlatOutput hover = qsc::ReferenceTrajectory::hold(Eigen::Vector3d(0, 0, 3), 0.3);
    double worst_tilt = 0.0;
    fly(v, &sim, [&](double) { return hover; }, 4.0, [&](double, const qs::QuadrotorSim& q) {
      worst_tilt = std::max(worst_tilt, std::acos(std::clamp((q.state().attitude * Eigen::Vector3d::UnitZ()).z(), -1.0, 1.0)));
    }, model);
    if (model > 0.0) {
      EXPECT_LT((sim.state().position - hover.position).norm(), 0.02) << "with the payload model";
    } else {
      // Without the model the moment of 50 g at 1 m is a large disturbance for the attitude loop.
      EXPECT_GT((sim.state().position - hover.position).norm(), 0.05) << "without the payload model";
    }
    RecordProperty(model > 0.0 ? "worst_tilt_with_model_rad" : "worst_tilt_without_model_rad",
                   std::to_string(worst_tilt));
  }
}

TEST(ClosedLoop, YawRecoversWithAHeldPayload) {
  const qgp::VehicleParams v;
  qs::QuadrotorSim sim(simFrom(v, 0.02));
  sim.resetHover(Eigen::Vector3d(0, 0, 3), -1.0);
  sim.attachPayload(0.02);
  const qgp::FlatOutput hover = qsc::ReferenceTrajectory::hold(Eigen::Vector3d(0, 0, 3), -2.356);
  double yaw = 0.0;
  fly(v, &sim, [&](double) { return hover; }, 10.0, [&](double, const qs::QuadrotorSim& q) {
    yaw = qgp::rpyFromRotation(q.state().attitude.toRotationMatrix()).z();
  }, 0.02);
  EXPECT_NEAR(qgp::wrapToPi(yaw - hover.yaw), 0.0, 0.02) << "yaw after 10 s [rad]";
  EXPECT_LT((sim.state().position - hover.position).norm(), 0.05);
}

class PlannedGrasp : public ::testing::TestWithParam<double> {};

TEST_P(PlannedGrasp, GripperStaysOnTheTargetDuringTheClosure) {
  const qgp::VehicleParams v;
  qgp::PlanRequest req;
  req.initial.position = Eigen::Vector3d(0, 4, 3);
  req.initial.yaw = -0.75 * M_PI;
  req.final.position = Eigen::Vector3d(0, -4, 3);
  req.final.yaw = -0.75 * M_PI;
  req.target_position = Eigen::Vector3d(0, 0, 0.478);
  req.target_velocity = Eigen::Vector3d(0, GetParam(), 0);
  req.mode = qgp::PlanMode::kGlobal;
  req.depart_payload_mass = 0.02;  // the departure is planned for the vehicle holding the target
  const qgp::PlanResult plan = qgp::GraspPlanner(v).plan(req);
  ASSERT_TRUE(plan.success) << plan.message;

  qs::QuadrotorSim sim(simFrom(v, 0.02));
  sim.resetHover(req.initial.position, req.initial.yaw);
  double max_grasp_error = 0.0, sq = 0.0;
  int n = 0;
  const double t_g = plan.graspTime(), t_end = t_g + plan.grasp_duration;
  // After the end the final point is held with zero derivatives (the spline's end snap is free).
  const auto reference = [&](double t) {
    qgp::FlatOutput f = plan.evaluate(v, t).flat;
    if (t > plan.totalDuration()) {
      f.velocity.setZero();
      f.acceleration.setZero();
      f.jerk.setZero();
      f.snap.setZero();
      f.yaw_rate = f.yaw_acceleration = 0.0;
    }
    return f;
  };
  double max_yaw_error = 0.0;
  fly(v, &sim, reference, plan.totalDuration() + 3.0,
      [&](double t, const qs::QuadrotorSim& q) {
        max_yaw_error = std::max(max_yaw_error, std::abs(qgp::wrapToPi(
            qgp::rpyFromRotation(q.state().attitude.toRotationMatrix()).z() - reference(t).yaw)));
        const qgp::TrajectorySample ref = plan.evaluate(v, t);
        sq += (q.state().position - ref.flat.position).squaredNorm();
        ++n;
        if (t >= t_g && t <= t_end) {
          max_grasp_error = std::max(max_grasp_error, (q.gripperPosition() - ref.target_position).norm());
        }
      }, 0.02, plan.graspTime() + plan.grasp_duration);
  // Yaw is the weak axis (k_M/k_F = 3.5 mm gives about 0.026 N m at hover), and the held payload's
  // products of inertia couple roll/pitch accelerations into it: a departure planned for the empty
  // vehicle saturated yaw (in the pipeline's pick-and-place it ran off by 2 rad). Planned for the loaded
  // vehicle, it holds.
  RecordProperty("max_yaw_error_rad", std::to_string(max_yaw_error));
  EXPECT_LT(max_yaw_error, 0.05) << "yaw error with the 20 g payload held after the closure [rad]";
  RecordProperty("max_grasp_error_mm", std::to_string(1e3 * max_grasp_error));
  EXPECT_LT(max_grasp_error, 0.005) << "gripper-to-target distance during the closure [m]";
  EXPECT_LT(std::sqrt(sq / n), 0.02) << "RMS position tracking error [m]";
  EXPECT_LT((sim.state().position - req.final.position).norm(), 0.02)
      << "final hover error [m]: " << (sim.state().position - req.final.position).transpose();
}

INSTANTIATE_TEST_SUITE_P(TargetSpeeds, PlannedGrasp, ::testing::Values(0.0, 1.0));

// The failsafe lands: the link dies at a given phase of the default grasp (thesis 7.2, held target after
// the closure); the onboard loop must bring the vertical speed to its 0.3 m/s descent within 1 s of
// entering the failsafe, stay level, and touch down (on the gripper, the lowest point) at <= 0.5 m/s.
struct LinkLoss {
  const char* name;
  double payload_mass;  // held once the closure ends
  // 0: at the fastest descent of the approach, 1: mid-closure (the gripper 0.48 m above the ground, and
  // levelling the tilted vehicle swings it down: the onboard loop, knowing its height from the last
  // packet, brakes and climbs while it levels), 2: early departure (holding).
  int when;
};

// The default scenario's grasp (thesis 7.2: hover at (0, 4, 3) to (0, -4, 3) past a target at 0.478 m
// moving at 1 m/s), its departure planned for `payload` [kg] held.
qgp::PlanRequest defaultGrasp(double payload) {
  qgp::PlanRequest req;
  req.initial.position = Eigen::Vector3d(0, 4, 3);
  req.initial.yaw = req.final.yaw = -0.75 * M_PI;
  req.final.position = Eigen::Vector3d(0, -4, 3);
  req.target_position = Eigen::Vector3d(0, 0, 0.478);
  req.target_velocity = Eigen::Vector3d(0, 1, 0);
  req.depart_payload_mass = payload;
  return req;
}

class FailsafeLanding : public ::testing::TestWithParam<LinkLoss> {};

TEST_P(FailsafeLanding, SettlesOnTheDescentRateLevelAndTouchesDownSoftly) {
  const qgp::VehicleParams v;
  const qgp::PlanRequest req = defaultGrasp(GetParam().payload_mass);
  const qgp::PlanResult plan = qgp::GraspPlanner(v).plan(req);
  ASSERT_TRUE(plan.success) << plan.message;
  const double t_g = plan.graspTime(), t_end = t_g + plan.grasp_duration;
  double lost = 0.0;
  if (GetParam().when == 0) {
    double fastest = 0.0;
    for (double t = 0.0; t < t_g; t += 0.01) {
      const double vz = plan.evaluate(v, t).flat.velocity.z();
      if (vz < fastest) fastest = vz, lost = t;
    }
    ASSERT_LT(fastest, -0.5) << "the approach descends";
  } else {
    lost = GetParam().when == 1 ? t_g + 0.5 * plan.grasp_duration : t_end + 0.3;
  }
  qs::QuadrotorSim sim(simFrom(v, 0.02));
  sim.resetHover(req.initial.position, req.initial.yaw);
  qsc::OnboardParams defaults;
  const double failsafe = lost + defaults.command_timeout, setpoint = -defaults.failsafe_descent_rate;
  double worst_speed_error = 0.0, worst_tilt = 0.0, descent_at_loss = 0.0;
  fly(v, &sim, [&](double t) { return plan.evaluate(v, t).flat; }, lost + 20.0,
      [&](double t, const qs::QuadrotorSim& q) {
        if (q.state().on_ground) return;
        if (std::abs(t - lost) < 5e-4) descent_at_loss = q.state().velocity.z();
        const double tilt = std::acos(std::clamp((q.state().attitude * Eigen::Vector3d::UnitZ()).z(), -1.0, 1.0));
        if (t >= failsafe + 0.5) worst_tilt = std::max(worst_tilt, tilt);
        if (t >= failsafe + 1.0) worst_speed_error = std::max(worst_speed_error, std::abs(q.state().velocity.z() - setpoint));
      },
      GetParam().payload_mass, t_end, lost);
  RecordProperty("vertical_speed_at_loss", std::to_string(descent_at_loss));
  RecordProperty("touchdown_speed", std::to_string(sim.lastTouchdownSpeed()));
  ASSERT_GE(sim.touchdowns(), 1) << "it landed within 20 s";
  EXPECT_TRUE(sim.state().on_ground);
  EXPECT_LT(worst_speed_error, 0.5) << "|v_z - setpoint| from 1 s after entering the failsafe [m/s] (at the loss: "
                                    << descent_at_loss << " m/s)";
  EXPECT_LT(worst_tilt, 0.3) << "tilt from 0.5 s after entering the failsafe [rad]";
  EXPECT_LE(sim.lastTouchdownSpeed(), 0.5) << "touchdown speed [m/s]";
}

INSTANTIATE_TEST_SUITE_P(
    DefaultGrasp, FailsafeLanding,
    ::testing::Values(LinkLoss{"fastest_approach_descent", 0.02, 0}, LinkLoss{"mid_closure", 0.02, 1},
                      LinkLoss{"departure_holding", 0.02, 2}),
    [](const ::testing::TestParamInfo<LinkLoss>& info) { return std::string(info.param.name); });

// The link dies at any instant of the default grasp (every 0.25 s from the start to the end of the
// departure, the target held from the closure's end), planned in the thesis' space and as the launch files
// plan it (10 + 5 extra points, rate margin 0.15, 1 N margin: a faster maneuver, 0.8 rad in the closure):
// the failsafe always lands it softly (<= 0.5 m/s), having braked its horizontal speed (below 1 m/s; 0.3 m/s
// but for losses low in the launch files' faster approach), and it stays landed. Levelling only, without
// braking, it touched down at up to the maneuver's speed (more than 2 m/s sideways).
class FailsafeLandingAnywhere : public ::testing::TestWithParam<bool> {};

TEST_P(FailsafeLandingAnywhere, EveryInstantOfTheGraspLandsSoftlyBrakedAndStaysDown) {
  const qgp::VehicleParams v;
  qgp::PlannerOptions options;
  if (GetParam()) {  // the launch files' planner
    options.rotor_force_margin = 1.0;
    options.shape.extra_control_points = 10;
    options.shape.extra_yaw_points = 5;
    options.shape.refine_samples = true;
    options.shape.solver = qgp::ShapeSolver::kSqp;
    options.shape.rate_margin = 0.15;
  }
  const qgp::PlanRequest req = defaultGrasp(0.02);
  const qgp::PlanResult plan = qgp::GraspPlanner(v, options).plan(req);
  ASSERT_TRUE(plan.success) << plan.message;
  const double t_end = plan.graspTime() + plan.grasp_duration;
  int cases = 0;
  double fastest_touchdown = 0.0, fastest_sideways = 0.0, farthest = 0.0;
  for (double lost = 0.25; lost < plan.totalDuration() - 0.1; lost += 0.25, ++cases) {
    qs::QuadrotorSim sim(simFrom(v, 0.02));
    sim.resetHover(req.initial.position, req.initial.yaw);
    double sideways = -1.0, at_touchdown = -1.0;
    Eigen::Vector3d lost_at = Eigen::Vector3d::Constant(NAN);
    bool down = false;
    double rest_height = NAN, rise = 0.0;  // the body's height after the touchdown, above its lowest
    fly(v, &sim, [&](double t) { return plan.evaluate(v, t).flat; }, lost + 15.0,
        [&](double t, const qs::QuadrotorSim& q) {
          if (!lost_at.allFinite() && t >= lost) lost_at = q.state().position;
          if (q.state().on_ground && !down) {
            at_touchdown = (q.state().position - lost_at).head<2>().norm();
            down = true;
          }
          if (!down) sideways = q.state().velocity.head<2>().norm();  // the last one before the touchdown
          if (down) {
            const double z = q.state().position.z();
            if (!(z >= rest_height)) rest_height = z;
            rise = std::max(rise, z - rest_height);
          }
        },
        0.02, t_end, lost);
    SCOPED_TRACE("link lost at t = " + std::to_string(lost) + " s");
    ASSERT_TRUE(down) << "it landed within 15 s";
    EXPECT_LT(rise, 0.01) << "and stayed down: the body's height above its lowest after the touchdown [m]";
    EXPECT_LE(sim.lastTouchdownSpeed(), 0.5) << "touchdown speed [m/s]";
    // (the hardest: the launch files' approach lost 1.3 m above the floor, descending at 2.5 m/s and moving at
    // 3 m/s: a second to the floor at 2 m/s^2 of braking, 0.8 m/s left)
    EXPECT_LT(sideways, 1.0) << "horizontal speed at the touchdown [m/s]";
    fastest_touchdown = std::max(fastest_touchdown, sim.lastTouchdownSpeed());
    fastest_sideways = std::max(fastest_sideways, sideways);
    farthest = std::max(farthest, at_touchdown);
  }
  EXPECT_GE(cases, static_cast<int>((plan.totalDuration() - 0.35) / 0.25));
  RecordProperty("cases", cases);
  RecordProperty("fastest_touchdown", std::to_string(fastest_touchdown));
  RecordProperty("fastest_sideways_at_touchdown", std::to_string(fastest_sideways));
  RecordProperty("farthest_from_the_loss", std::to_string(farthest));
  std::printf("%s: %d link losses over %.2f s: touchdowns at most %.2f m/s, sideways %.2f m/s, %.1f m from where the link died\n",
              GetParam() ? "the launch files' plan" : "the thesis' space", cases, plan.totalDuration(), fastest_touchdown,
              fastest_sideways, farthest);
}

INSTANTIATE_TEST_SUITE_P(Planners, FailsafeLandingAnywhere, ::testing::Bool(),
                         [](const ::testing::TestParamInfo<bool>& info) {
                           return std::string(info.param ? "launch_files" : "thesis_space");
                         });

// The planner's model is the simulator's: the plan's own rotor forces, fed open loop from the plan's
// state at an instant, fly the plan (no controller, no motor lag, the payload taken on when the plan's
// loaded departure begins). Over 0.1 s from every 0.1 s of the default grasp, in the thesis' space and
// with 10 + 5 extra points (C^3, whose forces step at the knots, and C^4): what the ideal loop would fly if
// it reproduced the plan's forces exactly. The flight errors of the fast plans are the loop's, not a
// model mismatch (quad_grasp_planner/doc/optimality.md, "An ideal loop without noise").
struct OpenLoopCase {
  const char* name;
  int extra_points;
  qgp::TransferTrajectory::Continuity continuity;
};

class PlannedForcesOpenLoop : public ::testing::TestWithParam<OpenLoopCase> {};

TEST_P(PlannedForcesOpenLoop, TheSimulatorFliesThePlansRotorForcesAsPlanned) {
  const qgp::VehicleParams v;
  qgp::PlannerOptions options;
  options.shape.extra_control_points = GetParam().extra_points;
  options.shape.extra_yaw_points = GetParam().extra_points / 2;
  options.shape.refine_samples = GetParam().extra_points > 0;
  options.shape.solver = qgp::ShapeSolver::kSqp;
  options.shape.continuity = GetParam().continuity;
  const qgp::PlanRequest req = defaultGrasp(0.02);
  const qgp::PlanResult plan = qgp::GraspPlanner(v, options).plan(req);
  ASSERT_TRUE(plan.success) << plan.message;
  const double loaded_from = plan.graspTime() + plan.grasp_duration, h = 1e-4;
  double worst_position = 0.0, worst_attitude = 0.0, worst_rate = 0.0, largest_rate = 0.0;
  int windows = 0;
  for (double start = 0.0; start + 0.1 <= plan.totalDuration(); start += 0.1, ++windows) {
    const qgp::VehicleState s0 = plan.evaluate(v, start).state;
    qs::SimState initial;
    initial.position = s0.position;
    initial.velocity = s0.velocity;
    initial.attitude = Eigen::Quaterniond(s0.R_W_B);
    initial.omega_B = s0.omega_B;
    initial.rotor_forces = s0.rotor_forces;
    qs::QuadrotorSim sim(simFrom(v, 0.0));
    sim.reset(initial);
    if (start >= loaded_from) sim.attachPayload(0.02);
    for (int k = 0; k < 1000; ++k) {
      const double t = start + k * h;
      if (t < loaded_from && t + h >= loaded_from) sim.attachPayload(0.02);
      sim.setRotorCommand(plan.evaluate(v, t + 0.5 * h).state.rotor_forces);  // the step's midpoint
      sim.step(h);
      const qgp::VehicleState r = plan.evaluate(v, t + h).state;
      const qs::SimState& q = sim.state();
      worst_position = std::max(worst_position, (q.position - r.position).norm());
      worst_attitude = std::max(worst_attitude, Eigen::AngleAxisd(r.R_W_B.transpose() * q.attitude.toRotationMatrix()).angle());
      worst_rate = std::max(worst_rate, (q.omega_B - r.omega_B).norm());
      largest_rate = std::max(largest_rate, r.omega_B.norm());
    }
  }
  EXPECT_GE(windows, 25);
  EXPECT_GT(largest_rate, 1.0) << "a plan that turns: the comparison means something [rad/s]";
  EXPECT_LT(worst_position, 2e-5) << "position drift over 0.1 s open loop [m]";
  EXPECT_LT(worst_attitude, 1e-3) << "attitude drift over 0.1 s open loop [rad]";
  EXPECT_LT(worst_rate, 0.02) << "body-rate drift over 0.1 s open loop [rad/s]";
  RecordProperty("worst_attitude_mrad", std::to_string(1e3 * worst_attitude));
  std::printf("%s: %d windows of 0.1 s, body rates up to %.1f rad/s: drift at most %.4f mm, %.3f mrad, %.4f rad/s\n",
              GetParam().name, windows, largest_rate, 1e3 * worst_position, 1e3 * worst_attitude, worst_rate);
}

INSTANTIATE_TEST_SUITE_P(
    Plans, PlannedForcesOpenLoop,
    ::testing::Values(OpenLoopCase{"thesis_space", 0, qgp::TransferTrajectory::Continuity::kC3},
                      OpenLoopCase{"extra_10_c3", 10, qgp::TransferTrajectory::Continuity::kC3},
                      OpenLoopCase{"extra_10_c4", 10, qgp::TransferTrajectory::Continuity::kC4}),
    [](const ::testing::TestParamInfo<OpenLoopCase>& info) { return std::string(info.param.name); });

}  // namespace
