// Compound grasp planning (thesis Alg. 1, ch. 7 scenarios): feasibility of the whole plan, gripper on
// the target during the closure, continuity at the junctions, fixed mode, bad input.
#include <gtest/gtest.h>

#include <limits>

#include "quad_grasp_planner/geometry.h"
#include "quad_grasp_planner/grasp_planner.h"
#include "test_utils.h"

namespace quad_grasp_planner {
namespace {

using testing::thesisRequest;

// repair_allowance: how much the final dense check may lengthen the plan the search found [s] (ours
// only misses the dense check by a hair; the thesis reference checks on a 10 ms grid).
void expectPlanIsPhysical(const VehicleParams& v, const PlanResult& plan, double repair_allowance = 0.01) {
  ASSERT_TRUE(plan.success) << plan.message;
  EXPECT_LE(plan.max_violation, 1e-6);
  ASSERT_FALSE(plan.samples.empty());
  const double t_g = plan.graspTime(), t_end = t_g + plan.grasp_duration;
  for (const TrajectorySample& s : plan.samples) {
    for (int i = 0; i < 4; ++i) {
      EXPECT_GE(s.state.rotor_forces(i), v.min_rotor_force - 1e-6) << "t = " << s.time;
      EXPECT_LE(s.state.rotor_forces(i), v.max_rotor_force + 1e-6) << "t = " << s.time;
    }
    EXPECT_TRUE(s.state.R_W_B.allFinite());
    if (s.time >= t_g && s.time <= t_end) {
      EXPECT_EQ(s.phase, Phase::kGrasp);
      EXPECT_LT((s.gripper_position - s.target_position).norm(), 1e-9) << "t = " << s.time;
    }
  }
  EXPECT_NEAR(plan.samples.back().time, plan.totalDuration(), 1e-12);
  // The anytime profile: ever shorter plans at later times within the search, the last one the plan
  // returned (the dense check's repair can only lengthen a transfer).
  ASSERT_FALSE(plan.progress.empty());
  for (size_t i = 1; i < plan.progress.size(); ++i) {
    EXPECT_GE(plan.progress[i].time, plan.progress[i - 1].time);
    EXPECT_LT(plan.progress[i].total, plan.progress[i - 1].total);
  }
  EXPECT_LE(plan.progress.back().time, plan.search_time);
  EXPECT_LE(plan.search_time, plan.planning_time);
  // (A free meeting is solved once more with the dense check inside, which may move t_g by the
  // meeting's tolerance either way.)
  EXPECT_GE(plan.totalDuration(), plan.progress.back().total - (plan.meeting == Meeting::kFree ? 2e-3 : 1e-12));
  EXPECT_LT(plan.totalDuration(), plan.progress.back().total + repair_allowance);
  // C^3 position and C^1 yaw across both junctions.
  for (double junction : {t_g, t_end}) {
    const double eps = 1e-9;
    const TrajectorySample a = plan.evaluate(v, junction - eps), b = plan.evaluate(v, junction + eps);
    EXPECT_LT((a.flat.position - b.flat.position).norm(), 1e-7);
    EXPECT_LT((a.flat.velocity - b.flat.velocity).norm(), 1e-7);
    EXPECT_LT((a.flat.acceleration - b.flat.acceleration).norm(), 1e-6);
    EXPECT_LT((a.flat.jerk - b.flat.jerk).norm(), 1e-5);
    EXPECT_NEAR(a.flat.yaw, b.flat.yaw, 1e-7);
    EXPECT_NEAR(a.flat.yaw_rate, b.flat.yaw_rate, 1e-6);
  }
}

TEST(GraspPlanner, FixedModeReproducesTheGivenClosure) {
  const VehicleParams v;
  const GraspPlanner planner(v);
  PlanRequest req = thesisRequest(1.0, "fixed");
  req.guess.xi = M_PI - 0.75 * M_PI - 0.3;  // a moving horizontal closure (thesis 7.3)
  const PlanResult plan = planner.plan(req);
  expectPlanIsPhysical(v, plan);
  EXPECT_EQ(plan.closure.xi, req.guess.xi);
  EXPECT_EQ(plan.closure.zeta, req.guess.zeta);
  EXPECT_EQ(plan.grasp_duration, req.guess.duration);
  ClosureTrajectory expected;
  ASSERT_EQ(expected.create(v, req.guess, req.target_position, req.target_velocity), "");
  expected.setYawReference(req.initial.yaw);
  const FlatOutput f = expected.evaluate(0.0);
  EXPECT_LT((plan.grasp_start.position - f.position).norm(), 1e-12);
  EXPECT_LT((plan.grasp_start.velocity - f.velocity).norm(), 1e-12);
  // The same closure; its yaw may be a turn away (the approach's winding is chosen).
  EXPECT_NEAR(wrapToPi(plan.grasp_start.yaw - f.yaw), 0.0, 1e-12);
}

TEST(GraspPlanner, LocalAndGlobalPlansAreFeasibleAndGlobalIsNoWorse) {
  const VehicleParams v;
  PlannerOptions options;
  options.time_budget = 1e9;  // a loaded machine must not change what is compared
  const GraspPlanner planner(v, options);
  for (double speed : {0.0, 1.0}) {
    const PlanResult local = planner.plan(thesisRequest(speed, "local"));
    expectPlanIsPhysical(v, local);
    const PlanResult global = planner.plan(thesisRequest(speed, "global"));
    expectPlanIsPhysical(v, global);
    EXPECT_LE(global.totalDuration(), local.totalDuration() + 1e-3)
        << "speed " << speed << ": global " << global.message << " / local " << local.message;
    // The target moves toward the final position: the plan is shorter (thesis 7.2).
  }
}

TEST(GraspPlanner, TheThesisReferenceConfigurationPlansAndOurLocalSearchIsNoWorse) {
  // The benchmark's reference (Nelder-Mead transfers on a 10 ms grid, SLSQP with finite differences)
  // must produce a real plan, or its ratios mean nothing.
  const VehicleParams v;
  PlannerOptions options;
  options.time_budget = 1e9;
  PlannerOptions thesis = options;
  thesis.thesis_reference = true;
  for (double speed : {0.0, 1.0}) {
    const PlanResult reference = GraspPlanner(v, thesis).plan(thesisRequest(speed, "local"));
    expectPlanIsPhysical(v, reference, 0.05);
    const PlanResult ours = GraspPlanner(v, options).plan(thesisRequest(speed, "local"));
    EXPECT_LE(ours.totalDuration(), reference.totalDuration() + 1e-3) << "speed " << speed;
  }
}

TEST(GraspPlanner, MovingTowardTheGoalShortensThePlan) {
  const VehicleParams v;
  const GraspPlanner planner(v);
  const PlanResult still = planner.plan(thesisRequest(0.0, "fixed"));
  const PlanResult moving = planner.plan(thesisRequest(-1.0, "fixed"));
  ASSERT_TRUE(still.success && moving.success);
  EXPECT_LT(moving.totalDuration(), still.totalDuration());
}

// The free meeting (Meeting::kFree): the target is given at t = 0 and the planner chooses t_g.
TEST(GraspPlanner, AFreeMeetingMeetsThePredictedTargetAndIsNeverLongerThanTheFixedMeetingItContains) {
  const VehicleParams v;
  PlannerOptions options;
  options.time_budget = 1e9;
  const GraspPlanner planner(v, options);
  for (const char* mode : {"fixed", "local", "global"}) {
    for (const Eigen::Vector3d& velocity : {Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(0, -1, 0), Eigen::Vector3d(0.6, 0.3, 0)}) {
      PlanRequest fixed = thesisRequest(0.0, mode);
      fixed.target_velocity = velocity;
      const PlanResult p_fixed = planner.plan(fixed);
      ASSERT_TRUE(p_fixed.success) << mode << ": " << p_fixed.message;
      // The same target, given where it is at t = 0: the fixed plan's t_g is one of the free search's
      // candidates (the approach to that meeting point takes exactly t_g).
      PlanRequest free = fixed;
      free.meeting = Meeting::kFree;
      free.target_position = fixed.target_position - velocity * p_fixed.graspTime();
      const PlanResult p_free = planner.plan(free);
      const std::string what = std::string(mode) + ", v_T = (" + std::to_string(velocity.x()) + ", " +
                               std::to_string(velocity.y()) + "): " + p_free.message;
      expectPlanIsPhysical(v, p_free);
      EXPECT_EQ(p_free.meeting, Meeting::kFree);
      // Fixed and local modes run the same closure search either way; the global search is the same
      // over a non-convex problem whose objective the free meeting changes, so its path (and the local
      // optimum it ends in) may differ: 0.1 % there.
      const double allowance = std::string(mode) == "global" ? 1e-3 * p_fixed.totalDuration() : 1e-3;
      EXPECT_LE(p_free.totalDuration(), p_fixed.totalDuration() + allowance) << what << " / fixed: " << p_fixed.message;
      // Where the target really is at the plan's grasp instant, and all through the closure.
      const Eigen::Vector3d at_t_g = free.target_position + velocity * p_free.graspTime();
      EXPECT_LT((p_free.meeting_point - at_t_g).norm(), 1e-9) << what;
      for (const TrajectorySample& s : p_free.samples) {
        if (s.phase != Phase::kGrasp) continue;
        EXPECT_LT((s.target_position - (free.target_position + velocity * s.time)).norm(), 1e-9) << what;
        EXPECT_LT((s.gripper_position - s.target_position).norm(), 1e-9) << what;
      }
    }
  }
}

// Re-planning in flight (quad_bringup's Replanner): from the flown plan's own state at a later instant,
// with the same target, warm-started from the plan's closure, its remaining t_g and its T_f. (Fixed mode,
// the flown closure kept, fails from most of these states: the search left this closure where its loaded
// departure is barely feasible, an island of durations that moves with the meeting point.)
TEST(GraspPlanner, AReplanFromTheFlownPlansStateMeetsTheSameTarget) {
  const VehicleParams v;
  PlannerOptions options;
  options.time_budget = 1e9;
  options.rotor_force_margin = 1.0;
  const GraspPlanner planner(v, options);
  PlanRequest req = thesisRequest(1.0, "global");
  req.meeting = Meeting::kFree;
  req.target_position = Eigen::Vector3d(0, -3.0, 0.478);
  req.depart_payload_mass = 0.02;  // a pick departs with the target
  const PlanResult first = planner.plan(req);
  ASSERT_TRUE(first.success) << first.message;
  for (const char* mode : {"local"}) {
    for (double t : {0.5, 1.0, 2.0, first.graspTime() - 0.4}) {
      PlanRequest replan = req;
      ASSERT_TRUE(parsePlanMode(mode, &replan.mode));
      replan.initial = FlatBoundary::fromFlatOutput(first.evaluate(v, t).flat);
      replan.target_position = req.target_position + req.target_velocity * t;
      replan.guess = first.closure;
      replan.grasp_time_guess = first.graspTime() - t;
      replan.depart_duration_guess = first.depart_duration;
      const PlanResult again = planner.plan(replan);
      ASSERT_TRUE(again.success) << mode << " from t = " << t << ": " << again.message;
      // The target is where it was: the meeting moves by what re-planning gains or loses in time (the
      // thesis' transfers are not time-consistent: up to 0.6 s here), not to another branch seconds away.
      EXPECT_LT(std::abs(t + again.graspTime() - first.graspTime()), 0.8) << mode << " from t = " << t << ": " << again.message;
      const Eigen::Vector3d at_t_g = replan.target_position + replan.target_velocity * again.graspTime();
      EXPECT_LT((again.meeting_point - at_t_g).norm(), 1e-9);
      EXPECT_LT((again.samples.front().flat.position - replan.initial.position).norm(), 1e-12);
    }
  }
}

// A fixed re-plan whose closure moved with the meeting breaks the departure found for it: §7.1's states as a
// free meeting, the launch files' shaping, re-planned from the flown plan's state. From the moved closure the
// thesis' space has only an 18 s island, and no duration up to 30 s passes the dense check, so without the
// flown departure the re-plan is refused (the mission then asks local mode, which moves the closure); with
// it, the departure is shaped from the flown one and the closure kept.
TEST(GraspPlanner, AFixedReplanWhoseClosureMovedShapesItsDepartureFromTheFlownOne) {
  const VehicleParams v;
  PlannerOptions options;  // as the launch files plan
  options.rotor_force_margin = 1.0;
  options.shape.extra_control_points = 10;
  options.shape.extra_yaw_points = 5;
  options.shape.rate_margin = 0.15;
  options.shape.refine_samples = true;
  options.shape.solver = ShapeSolver::kSqp;
  options.time_budget = 10.0;  // a backstop: the searches end on their own here
  const GraspPlanner planner(v, options);
  PlanRequest req = thesisRequest(0.0, "global");
  req.guess.zeta = M_PI_2;
  req.guess.xi = M_PI - v.gripper_zenith;  // the benchmark's "7.1 fixed hover-h"
  req.guess.duration = v.min_grasp_duration;
  req.meeting = Meeting::kFree;
  const PlanResult flown = planner.plan(req);
  ASSERT_TRUE(flown.success) << flown.message;
  for (double t : {0.1, 0.5, 1.0}) {
    PlanRequest replan = req;
    replan.mode = PlanMode::kFixed;
    replan.initial = FlatBoundary::fromFlatOutput(flown.evaluate(v, t).flat);
    replan.guess = flown.closure;
    replan.grasp_time_guess = flown.graspTime() - t;
    replan.depart_duration_guess = flown.depart_duration;
    const PlanResult cold = planner.plan(replan);
    EXPECT_FALSE(cold.success) << "from t = " << t << ": the thesis' departure is an island here";
    replan.depart_guess = flown.depart.freeShape();
    const PlanResult again = planner.plan(replan);
    ASSERT_TRUE(again.success) << "from t = " << t << ": " << again.message;
    EXPECT_NE(again.message.find("the departure shaped from the guess"), std::string::npos) << again.message;
    EXPECT_LE(again.max_violation, 0.0);
    EXPECT_LT(std::abs(again.depart_duration - flown.depart_duration), options.island_slack) << "from t = " << t;
    // The closure kept (its meeting moves by what the re-planned approach gains: the thesis' transfers are
    // not time-consistent), the target met where it is then.
    EXPECT_EQ(again.closure.closure_class, flown.closure.closure_class);
    EXPECT_NEAR(again.closure.xi, flown.closure.xi, 1e-9);
    EXPECT_NEAR(again.closure.duration, flown.closure.duration, 1e-9);
    EXPECT_LT(std::abs(t + again.graspTime() - flown.graspTime()), 0.8) << "from t = " << t;
    EXPECT_LT((again.meeting_point - replan.target_position).norm(), 1e-9) << "a target at rest";
  }
}

TEST(GraspPlanner, AFreeMeetingWithATargetTheVehicleCannotCatchFailsWithAReason) {
  const VehicleParams v;
  PlannerOptions options;
  options.time_budget = 1e9;
  PlanRequest req = thesisRequest(0.0, "fixed");
  req.meeting = Meeting::kFree;
  req.target_position = Eigen::Vector3d(0, 0, 0.478);
  // Away from the vehicle at 29 m/s with transfers of at most 5 s (this vehicle, 8 g of thrust, catches
  // it in 10 s, 292 m away).
  req.target_velocity = Eigen::Vector3d(0, -29, 0);
  options.transfer.max_duration = 5.0;
  const PlanResult plan = GraspPlanner(v, options).plan(req);
  EXPECT_FALSE(plan.success) << plan.message;
  EXPECT_NE(plan.message.find("target"), std::string::npos) << plan.message;
  EXPECT_TRUE(plan.samples.empty());
}

TEST(GraspPlanner, IsDeterministic) {
  const VehicleParams v;
  PlannerOptions options;
  options.time_budget = 1e9;  // no wall-clock dependence
  const GraspPlanner planner(v, options);
  const PlanResult a = planner.plan(thesisRequest(1.0, "global"));
  const PlanResult b = planner.plan(thesisRequest(1.0, "global"));
  ASSERT_TRUE(a.success && b.success);
  EXPECT_EQ(a.totalDuration(), b.totalDuration());
  EXPECT_EQ(a.closure.zeta, b.closure.zeta);
  EXPECT_EQ(a.evaluations, b.evaluations);
}

TEST(GraspPlanner, BadInputFailsWithAClearMessage) {
  const VehicleParams v;
  const GraspPlanner planner(v);
  const auto expectFailure = [&](PlanRequest req, const std::string& needle) {
    const PlanResult r = planner.plan(req);
    EXPECT_FALSE(r.success);
    EXPECT_NE(r.message.find(needle), std::string::npos) << "message: " << r.message;
    EXPECT_TRUE(r.samples.empty());
  };
  PlanRequest req = thesisRequest(0.0, "global");
  req.initial.position.x() = std::nan("");
  expectFailure(req, "initial.position is not finite");
  req = thesisRequest(0.0, "global");
  req.target_velocity.y() = std::numeric_limits<double>::infinity();
  expectFailure(req, "target_velocity is not finite");
  req = thesisRequest(0.0, "global");
  req.final.position.x() = 5000.0;
  expectFailure(req, "final.position has magnitude");
  // Modes and classes are enums at the API; their strings are parsed once, at the boundaries.
  PlanMode mode = PlanMode::kFixed;
  EXPECT_FALSE(parsePlanMode("fastest", &mode));
  EXPECT_TRUE(parsePlanMode("", &mode) && mode == PlanMode::kGlobal);
  ClassChoice choice = ClassChoice::kVertical;
  EXPECT_FALSE(parseClassChoice("diagonal", &choice));
  EXPECT_TRUE(parseClassChoice("", &choice) && choice == ClassChoice::kAuto);
  EXPECT_TRUE(parseClassChoice(toString(ClassChoice::kHorizontal), &choice) && choice == ClassChoice::kHorizontal);
  req = thesisRequest(0.0, "global");
  req.sample_period = 5.0;
  expectFailure(req, "sample_period");
  req = thesisRequest(0.0, "global");
  req.min_grasp_duration = 100.0;
  expectFailure(req, "min_grasp_duration");
  req = thesisRequest(0.0, "fixed");
  req.guess.duration = -1.0;
  expectFailure(req, "guess.duration");
  req = thesisRequest(0.0, "fixed");
  req.guess.xi = 2.0;
  expectFailure(req, "admissible interval");
  req = thesisRequest(0.0, "global");
  req.initial.acceleration = Eigen::Vector3d(0, 0, 45.0);  // needs m (g + 45) / 4 = 10.3 N per rotor
  expectFailure(req, "initial state needs rotor forces");

  VehicleParams weak = v;
  weak.max_rotor_force = 1.5;  // 4 F_max < m g
  const PlanResult r = GraspPlanner(weak).plan(thesisRequest(0.0, "global"));
  EXPECT_FALSE(r.success);
  EXPECT_NE(r.message.find("cannot hover"), std::string::npos) << r.message;
}

TEST(GraspPlanner, EachPhaseIsPlannedForTheVehicleThatFliesIt) {
  const VehicleParams v;
  const GraspPlanner planner(v);
  const double m_p = 0.02;
  for (const bool pick : {true, false}) {
    PlanRequest req = thesisRequest(0.5, "global");
    (pick ? req.depart_payload_mass : req.approach_payload_mass) = m_p;
    const PlanResult plan = planner.plan(req);
    SCOPED_TRACE(pick ? "pick" : "place");
    expectPlanIsPhysical(v, plan);
    // Independently: every phase at 1 ms with the vehicle that flies it (the payload is held from the
    // end of a pick's closure, and until the start of a place's: it leaves as the gripper opens at t_g).
    const double t_g = plan.graspTime(), t_f = t_g + plan.grasp_duration;
    for (double t = 0.0; t <= plan.totalDuration(); t += 1e-3) {
      const bool loaded = pick ? t > t_f : t < t_g;
      VehicleState s;
      const TrajectorySample sample = plan.evaluate(v, t);
      ASSERT_EQ(flatToState(v.withPayload(loaded ? m_p : 0.0), sample.flat, &s), FlatMapStatus::kOk);
      // and the plan's own samples give that vehicle's forces (a place's closure: the empty vehicle's)
      EXPECT_LT((sample.state.rotor_forces - s.rotor_forces).norm(), 1e-9) << "t = " << t;
      EXPECT_GE(s.rotor_forces.minCoeff(), v.min_rotor_force - 1e-6) << "t = " << t;
      EXPECT_LE(s.rotor_forces.maxCoeff(), v.max_rotor_force + 1e-6) << "t = " << t;
    }
  }
  // Why it matters: the departure planned for the empty vehicle asks the loaded one for forces
  // outside the limits (its products of inertia and its centre of mass 2.6 cm off O_B).
  const PlanResult empty = planner.plan(thesisRequest(0.5, "global"));
  ASSERT_TRUE(empty.success) << empty.message;
  double worst = -1e9;
  for (double t = empty.graspTime() + empty.grasp_duration + 1e-3; t <= empty.totalDuration(); t += 1e-3) {
    VehicleState s;
    ASSERT_EQ(flatToState(v.withPayload(m_p), empty.evaluate(v, t).flat, &s), FlatMapStatus::kOk);
    worst = std::max({worst, v.min_rotor_force - s.rotor_forces.minCoeff(), s.rotor_forces.maxCoeff() - v.max_rotor_force});
  }
  EXPECT_GT(worst, 0.1) << "the empty vehicle's departure flown with the payload [N beyond a limit]";
  // Bad payloads.
  PlanRequest req = thesisRequest(0.0, "global");
  req.depart_payload_mass = -0.1;
  EXPECT_NE(planner.plan(req).message.find("depart_payload_mass = -0.1 kg must be finite and >= 0"), std::string::npos);
  req.depart_payload_mass = 5.0;
  const PlanResult heavy = planner.plan(req);
  EXPECT_FALSE(heavy.success);
  EXPECT_NE(heavy.message.find("cannot hover"), std::string::npos) << heavy.message;
}

// A leg flown holding a payload is planned for the loaded vehicle's centre of mass, r_C = r_B + R c (c 2.6 cm
// off O_B for 20 g at the gripper): Newton's law, m_L r_C'' = u1 z_B - m_L g e3, holds for the plan's own
// attitude and thrust. With O_B taken for the flat output it was off by d^2(R c)/dt^2 (the body's path and
// attitude are then not both flyable). The samples still give O_B: from the request's states, continuous
// across the closure, its velocity the derivative of its position.
TEST(GraspPlanner, ALegFlownHoldingAPayloadIsPlannedForItsCentreOfMass) {
  const VehicleParams v;
  const double m_p = 0.02;
  const VehicleParams loaded = v.withPayload(m_p);
  ASSERT_GT(loaded.com_offset.norm(), 0.02);
  for (const int extra : {0, 4}) {
    PlannerOptions options;
    options.time_budget = 1e9;
    options.shape.extra_control_points = extra;
    options.shape.extra_yaw_points = extra;
    const GraspPlanner planner(v, options);
    for (const bool pick : {true, false}) {
      PlanRequest req = thesisRequest(0.5, "global");
      (pick ? req.depart_payload_mass : req.approach_payload_mass) = m_p;
      const PlanResult plan = planner.plan(req);
      SCOPED_TRACE(std::string(pick ? "pick" : "place") + ", " + std::to_string(extra) + " extra points");
      ASSERT_TRUE(plan.success) << plan.message;
      const double t_g = plan.graspTime(), t_f = t_g + plan.grasp_duration, total = plan.totalDuration();
      EXPECT_LT((plan.evaluate(v, 0.0).flat.position - req.initial.position).norm(), 1e-9);
      EXPECT_LT((plan.evaluate(v, total).flat.position - req.final.position).norm(), 1e-9);
      const double junction = pick ? t_f : t_g;
      EXPECT_LT((plan.evaluate(v, junction - 1e-7).flat.position - plan.evaluate(v, junction + 1e-7).flat.position).norm(), 1e-5);
      // Along the loaded transfer, by central differences of the samples (h = 1 ms).
      const double h = 1e-3, from = pick ? t_f : 0.0, to = pick ? total : t_g;
      const auto com = [&](double t) {
        const TrajectorySample s = plan.evaluate(v, t);
        return Eigen::Vector3d(s.flat.position + s.state.R_W_B * loaded.com_offset);
      };
      double newton = 0.0, offset_acceleration = 0.0, velocity = 0.0;
      for (double t = from + 2.0 * h; t <= to - 2.0 * h; t += 0.01) {
        const TrajectorySample s = plan.evaluate(v, t);
        const Eigen::Vector3d a_c = (com(t + h) - 2.0 * com(t) + com(t - h)) / (h * h);
        const Eigen::Vector3d a_model = s.state.thrust / loaded.mass * s.state.R_W_B.col(2) - v.gravity * Eigen::Vector3d::UnitZ();
        newton = std::max(newton, (a_c - a_model).norm());
        const auto body = [&](double x) { return plan.evaluate(v, x).flat.position; };
        offset_acceleration = std::max(offset_acceleration, (a_c - (body(t + h) - 2.0 * body(t) + body(t - h)) / (h * h)).norm());
        velocity = std::max(velocity, ((body(t + h) - body(t - h)) / (2.0 * h) - s.flat.velocity).norm());
      }
      EXPECT_LT(newton, 2e-3) << "m/s^2: the centre of mass against the plan's thrust";
      EXPECT_GT(offset_acceleration, 0.05) << "m/s^2: d^2(R c)/dt^2, what O_B as the flat output left out";
      EXPECT_LT(velocity, 1e-4) << "m/s: O_B's velocity against its position's derivative";
    }
  }
}

TEST(GraspPlanner, TheBudgetStopsEveryPhaseOfTheGlobalSearch) {
  // A budget that has run out before the search starts: the guess' first evaluation is all that
  // happens (seeds and runs check the budget), and the answer says the budget stopped it.
  const VehicleParams v;
  PlannerOptions options;
  options.time_budget = 1e-9;
  const GraspPlanner planner(v, options);
  PlanRequest req = thesisRequest(0.0, "global");
  const PlanResult r = planner.plan(req);
  EXPECT_LE(r.evaluations, 2) << r.message;
  if (r.success) {
    expectPlanIsPhysical(v, r);
    EXPECT_NE(r.message.find("time budget"), std::string::npos) << r.message;
  } else {
    EXPECT_NE(r.message.find("planning budget"), std::string::npos) << r.message;
  }
}

class GraspPlannerRandomTest : public ::testing::TestWithParam<unsigned> {};

TEST_P(GraspPlannerRandomTest, AnyRequestGivesAPhysicalPlanOrAReason) {
  // Moving boundary states, random targets and guesses of either class, admissible or not: every
  // answer is a plan within the limits or a failure that says why; never NaN, never a crash.
  testing::Random rng(GetParam());
  const VehicleParams v;
  PlannerOptions options;
  options.time_budget = 1e9;
  const GraspPlanner planner(v, options);
  for (int k = 0; k < 4; ++k) {
    PlanRequest req;
    req.initial.position = Eigen::Vector3d(0, 4, 3) + rng.vector(1.5);
    req.initial.velocity = rng.vector(0.5);
    req.initial.acceleration = rng.vector(0.5);
    req.initial.yaw = rng.uniform(-3, 3);
    req.initial.yaw_rate = rng.uniform(-0.3, 0.3);
    req.final.position = Eigen::Vector3d(0, -4, 3) + rng.vector(1.5);
    req.final.velocity = rng.vector(0.5);
    req.final.yaw = rng.uniform(-3, 3);
    req.target_position = Eigen::Vector3d(0, 0, 0.5) + rng.vector(0.5);
    req.target_velocity = rng.vector(0.8);
    req.target_velocity.z() = 0.0;
    req.guess.closure_class = rng.uniform(0, 1) < 0.5 ? ClosureClass::kHorizontal : ClosureClass::kVertical;
    req.guess.zeta = rng.uniform(-M_PI, M_PI);
    req.guess.xi = rng.uniform(0.0, M_PI);
    req.guess.xi_rate = rng.uniform(-1, 1);
    req.guess.duration = rng.uniform(0.1, 0.5);
    req.guess.direction = rng.uniform(0, 1) < 0.5 ? 1 : -1;
    for (const PlanMode mode : {PlanMode::kFixed, PlanMode::kLocal}) {
      req.mode = mode;
      const PlanResult r = planner.plan(req);
      if (r.success) {
        expectPlanIsPhysical(v, r);
        for (const TrajectorySample& s : r.samples) {
          ASSERT_TRUE(s.flat.position.allFinite() && s.state.rotor_forces.allFinite()) << toString(mode) << " t = " << s.time;
        }
      } else {
        EXPECT_FALSE(r.message.empty()) << toString(mode);
        EXPECT_TRUE(r.samples.empty()) << toString(mode);
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Seeds, GraspPlannerRandomTest, ::testing::ValuesIn(testing::seeds()));

TEST(GraspPlanner, UnreachableTargetFailsWithAReason) {
  const VehicleParams v;
  // Without aerodynamic drag the table 7.1 vehicle covers 900 m in under 30 s, so the transfer range
  // is what makes this target unreachable here.
  PlannerOptions options;
  options.time_budget = 0.5;
  options.transfer.max_duration = 3.0;
  const GraspPlanner planner(v, options);
  PlanRequest req = thesisRequest(0.0, "global");
  req.target_position = Eigen::Vector3d(900, 0, 0);
  const PlanResult r = planner.plan(req);
  EXPECT_FALSE(r.success);
  EXPECT_NE(r.message.find("no feasible"), std::string::npos) << r.message;
  EXPECT_TRUE(r.samples.empty());
}

// MODE_TRANSFER: the departure of a pick, re-planned alone from the closure's end (what the mission asks
// after a target turned): it starts and ends on the given states, flies with the payload within the
// limits, and is never longer than the compound plan's own departure (its warm start is one candidate).
TEST(GraspPlanner, ATransferAloneJoinsItsStatesWithinTheLimitsAndIsNoLongerThanTheDepartureItReplaces) {
  const VehicleParams v;
  PlannerOptions options;
  options.rotor_force_margin = 1.0;
  const double m_p = 0.02;
  PlanRequest pick = thesisRequest(0.5, "global");
  pick.depart_payload_mass = m_p;
  const PlanResult grasp = GraspPlanner(v, options).plan(pick);
  ASSERT_TRUE(grasp.success) << grasp.message;
  PlanRequest leg;
  leg.mode = PlanMode::kTransfer;
  leg.initial = FlatBoundary::fromFlatOutput(grasp.grasp_end);
  leg.final = pick.final;
  leg.depart_payload_mass = m_p;
  leg.depart_duration_guess = grasp.depart_duration;
  for (const int extra : {-1, 4}) {
    SCOPED_TRACE(extra);
    leg.extra_control_points = extra;
    const PlanResult t = GraspPlanner(v, options).plan(leg);
    ASSERT_TRUE(t.success) << t.message;
    EXPECT_GT(t.rotor_force_margin, 0.0) << t.message;
    EXPECT_EQ(t.graspTime(), 0.0);
    EXPECT_EQ(t.grasp_duration, 0.0);
    EXPECT_LE(t.depart_duration, grasp.depart_duration + 1e-9);
    EXPECT_LE(t.max_violation, 1e-9);
    ASSERT_GE(t.samples.size(), 2u);
    EXPECT_LT((t.samples.front().flat.position - leg.initial.position).norm(), 1e-9);
    EXPECT_LT((t.samples.front().flat.velocity - leg.initial.velocity).norm(), 1e-9);
    EXPECT_LT((t.samples.front().flat.jerk - leg.initial.jerk).norm(), 1e-6);
    EXPECT_LT((t.samples.back().flat.position - leg.final.position).norm(), 1e-9);
    EXPECT_LT(t.samples.back().flat.velocity.norm(), 1e-9);
    for (const TrajectorySample& s : t.samples) {
      EXPECT_EQ(s.phase, Phase::kDepart);
      VehicleState loaded;
      ASSERT_EQ(flatToState(v.withPayload(m_p), s.flat, &loaded), FlatMapStatus::kOk);
      // Within the margin the plan keeps (the closure's end, flown loaded, may need less than 1 N of it).
      EXPECT_GE(loaded.rotor_forces.minCoeff(), v.min_rotor_force + t.rotor_force_margin - 1e-6) << "t = " << s.time;
      EXPECT_LE(loaded.rotor_forces.maxCoeff(), v.max_rotor_force - t.rotor_force_margin + 1e-6) << "t = " << s.time;
      EXPECT_LT((s.target_position - s.gripper_position).norm(), 1e-12) << "the held target is on the gripper";
    }
    if (extra > 0) {
      EXPECT_LT(t.depart_duration, grasp.depart_duration - 0.1) << "the extra points shorten it";
    }
  }
  leg.extra_control_points = 25;
  EXPECT_NE(GraspPlanner(v, options).plan(leg).message.find("extra_control_points = 25 is outside [-1, 24]"),
            std::string::npos);
}

// A budget in evaluations (what lockstep re-plans use) stops the search at that count, whatever the
// machine's speed: the same request gives the same plan, and a larger budget is never worse.
TEST(GraspPlanner, ABudgetInEvaluationsStopsTheSearchTheSameWayEveryTime) {
  const VehicleParams v;
  PlannerOptions options;
  options.time_budget = 1e3;  // the wall clock never binds here
  PlanRequest req = thesisRequest(0.5, "local");
  req.max_evaluations = 40;
  const PlanResult a = GraspPlanner(v, options).plan(req), b = GraspPlanner(v, options).plan(req);
  ASSERT_TRUE(a.success) << a.message;
  EXPECT_LE(a.evaluations, 40 + 2) << a.message;
  EXPECT_NE(a.message.find("evaluation budget"), std::string::npos) << a.message;
  EXPECT_EQ(a.evaluations, b.evaluations);
  EXPECT_EQ(a.totalDuration(), b.totalDuration()) << "bit for bit";
  EXPECT_EQ(a.closure.zeta, b.closure.zeta);
  req.max_evaluations = 400;
  const PlanResult more = GraspPlanner(v, options).plan(req);
  ASSERT_TRUE(more.success) << more.message;
  EXPECT_GT(more.evaluations, a.evaluations);
  EXPECT_LE(more.totalDuration(), a.totalDuration() + 1e-9);
}

// The global search's classes, local runs and polish run as tasks on threads of their own (each on a
// problem of its own): on one thread or three, fixed or free meeting, with or without a budget in
// evaluations, the plan is the same bit for bit, and so are the evaluations it took (not the times of
// its improvements).
TEST(GraspPlanner, TheGlobalSearchPlansTheSameOnOneThreadOrMany) {
  const VehicleParams v;
  PlannerOptions options;
  options.time_budget = 1e3;  // the wall clock never binds here
  for (int budget : {0, 60}) {
    for (const char* meeting : {"fixed", "free"}) {
      PlanRequest req = thesisRequest(1.0, "global");
      ASSERT_TRUE(parseMeeting(meeting, &req.meeting));
      req.max_evaluations = budget;
      PlannerOptions one = options, many = options;
      one.search_threads = 1;
      many.search_threads = 3;
      const PlanResult a = GraspPlanner(v, one).plan(req), b = GraspPlanner(v, many).plan(req);
      ASSERT_TRUE(a.success) << a.message;
      ASSERT_TRUE(b.success) << b.message;
      EXPECT_EQ(a.totalDuration(), b.totalDuration()) << meeting << ", budget " << budget;
      EXPECT_EQ(a.closure.zeta, b.closure.zeta);
      EXPECT_EQ(a.closure.xi, b.closure.xi);
      EXPECT_EQ(a.evaluations, b.evaluations);
      if (budget > 0) {
        EXPECT_NE(a.message.find("evaluation budget"), std::string::npos) << "the budget binds: " << a.message;
      }
      // The improvements over time depend on the threads' timing; they still only improve.
      ASSERT_FALSE(b.progress.empty());
      for (size_t i = 1; i < b.progress.size(); ++i) {
        EXPECT_LT(b.progress[i].total, b.progress[i - 1].total);
        EXPECT_GE(b.progress[i].time, b.progress[i - 1].time);
      }
    }
  }
}

// The search knows no floor (z = 0): a plan that takes the body or the gripper below min_height is
// refused with where it goes, not flown into the ground.
TEST(GraspPlanner, APlanIntoTheFloorIsRefusedWithWhereItGoes) {
  const VehicleParams v;
  PlannerOptions options;
  EXPECT_EQ(options.min_height, -std::numeric_limits<double>::infinity()) << "the thesis' world has no floor";
  options.min_height = 0.05;  // the planner node's
  const PlanResult ok = GraspPlanner(v, options).plan(thesisRequest(0.0, "global"));
  ASSERT_TRUE(ok.success) << ok.message;
  double lowest = 1e9;
  for (const TrajectorySample& s : ok.samples) lowest = std::min({lowest, s.flat.position.z(), s.gripper_position.z()});
  EXPECT_GE(lowest, 0.05);
  options.min_height = lowest + 0.01;  // a floor 1 cm above the plan's lowest point
  const PlanResult refused = GraspPlanner(v, options).plan(thesisRequest(0.0, "global"));
  EXPECT_FALSE(refused.success);
  EXPECT_TRUE(refused.samples.empty());
  EXPECT_NE(refused.message.find("below the floor clearance min_height"), std::string::npos) << refused.message;
  EXPECT_NE(refused.message.find("to z = "), std::string::npos) << refused.message;
}

}  // namespace
}  // namespace quad_grasp_planner

namespace quad_grasp_planner {
namespace {

// A tilt limit along the whole plan (PlannerOptions::max_tilt, the request's max_tilt): every transfer
// check and the dense check's repair keep it, and the plan reports its largest tilt.
TEST(GraspPlanner, ARequestsTiltLimitHoldsAlongTheWholePlan) {
  const VehicleParams v;
  const PlanResult free_tilt = GraspPlanner(v).plan(thesisRequest(0.0, "global"));
  ASSERT_TRUE(free_tilt.success) << free_tilt.message;
  ASSERT_GT(free_tilt.max_tilt, 0.3);
  PlanRequest req = thesisRequest(0.0, "global");
  req.max_tilt = free_tilt.max_tilt - 0.15;
  const PlanResult limited = GraspPlanner(v).plan(req);
  ASSERT_TRUE(limited.success) << limited.message;
  EXPECT_LE(limited.max_tilt, req.max_tilt + 1e-9);
  for (const TrajectorySample& s : limited.samples) {
    EXPECT_LE(std::acos(std::clamp(s.state.R_W_B(2, 2), -1.0, 1.0)), req.max_tilt + 1e-9) << "t = " << s.time;
  }
  EXPECT_GE(limited.totalDuration(), free_tilt.totalDuration() - 1e-6) << "a limit cannot shorten the optimum found";
  EXPECT_LE(limited.max_violation, 0.0);
  EXPECT_NE(limited.message.find("searched again with the tilt limit"), std::string::npos) << limited.message;
  // A limit the plan keeps anyway changes nothing: it is planned as without one, and checked at 1 ms.
  req.max_tilt = free_tilt.max_tilt + 0.05;
  const PlanResult kept = GraspPlanner(v).plan(req);
  ASSERT_TRUE(kept.success) << kept.message;
  EXPECT_EQ(kept.totalDuration(), free_tilt.totalDuration());
  EXPECT_EQ(kept.message.find("searched again"), std::string::npos) << kept.message;
  EXPECT_GE(kept.max_tilt, free_tilt.max_tilt - 1e-12);
  req.max_tilt = 4.0;
  const PlanResult refused = GraspPlanner(v).plan(req);
  EXPECT_FALSE(refused.success);
  EXPECT_NE(refused.message.find("max_tilt = 4 rad must be at most pi"), std::string::npos) << refused.message;
  // Refused by a planner with a limit of its own too (the planner node's 1.2 rad).
  PlannerOptions node;
  node.max_tilt = 1.2;
  req.max_tilt = std::numeric_limits<double>::quiet_NaN();
  const PlanResult not_a_number = GraspPlanner(v, node).plan(req);
  EXPECT_FALSE(not_a_number.success);
  EXPECT_NE(not_a_number.message.find("max_tilt = nan rad must be at most pi"), std::string::npos) << not_a_number.message;
  req.max_tilt = 1.2;  // the planner's own: planned as without it, and kept
  const PlanResult own = GraspPlanner(v, node).plan(req);
  ASSERT_TRUE(own.success) << own.message;
  EXPECT_EQ(own.totalDuration(), free_tilt.totalDuration());
}

// The searches know no floor at first; a best plan into it is searched again with the floor in every
// transfer check, and that plan keeps the clearance.
TEST(GraspPlanner, APlanIntoTheFloorIsSearchedAgainWithTheFloor) {
  const VehicleParams v;
  PlannerOptions options;  // the planner node's (launch files: 1 N margin), and the controller's tilt
  options.min_height = 0.05;
  options.rotor_force_margin = 1.0;
  options.max_tilt = 1.2;
  options.tilt_in_search = true;  // with the tilt in every check, this search's best plan dives into the floor
  PlanRequest req = thesisRequest(0.0, "global");  // the section 7.1 pick of the pipeline rostest
  req.depart_payload_mass = 0.02;
  const PlanResult plan = GraspPlanner(v, options).plan(req);
  ASSERT_TRUE(plan.success) << plan.message;
  EXPECT_LE(plan.max_tilt, 1.2 + 1e-9);
  for (const TrajectorySample& s : plan.samples) {
    EXPECT_GE(std::min(s.flat.position.z(), s.gripper_position.z()), 0.05) << "t = " << s.time;
  }
  options.floor_in_search = true;  // the same search with the floor from the start
  const PlanResult with_floor = GraspPlanner(v, options).plan(req);
  ASSERT_TRUE(with_floor.success) << with_floor.message;
  for (const TrajectorySample& s : with_floor.samples) {
    EXPECT_GE(std::min(s.flat.position.z(), s.gripper_position.z()), 0.05) << "t = " << s.time;
  }
  EXPECT_NE(plan.message.find("searched again with the floor clearance"), std::string::npos) << plan.message;
  EXPECT_NE(plan.message.find("takes the gripper to z = "), std::string::npos) << "says what the first one did";
  EXPECT_EQ(with_floor.message.find("searched again"), std::string::npos) << with_floor.message;
}

}  // namespace
}  // namespace quad_grasp_planner

namespace quad_grasp_planner {
namespace {

// The yaw's winding is chosen, not assumed to be the nearest turn: for the thesis' 7.3 moving horizontal
// closure, turning the heading a full turn the other way makes the thesis-space approach shorter.
TEST(GraspPlanner, EachTransfersYawWindingIsChosen) {
  const VehicleParams v;
  const GraspPlanner planner(v);
  PlanRequest req = thesisRequest(1.0, "fixed");
  req.guess.xi = M_PI - 0.75 * M_PI - 0.3;
  const PlanResult plan = planner.plan(req);
  ASSERT_TRUE(plan.success) << plan.message;
  EXPECT_NE(plan.message.find("; the approach"), std::string::npos) << plan.message;
  EXPECT_NE(plan.message.find("took another winding of the yaw"), std::string::npos) << plan.message;
  EXPECT_GT(std::abs(plan.grasp_start.yaw - req.initial.yaw), M_PI) << "not the nearest turn";
  // The nearest turn's own minimum (the same closure, the same search) is longer.
  ClosureTrajectory nearest;
  ASSERT_EQ(nearest.create(v, req.guess, req.target_position, req.target_velocity), "");
  nearest.setYawReference(req.initial.yaw);
  const MinTimeTransferResult near_turn =
      minTimeTransfer(v, req.initial, FlatBoundary::fromFlatOutput(nearest.evaluate(0.0)), planner.options().transfer);
  ASSERT_TRUE(near_turn.feasible) << near_turn.message;
  EXPECT_LT(plan.approach_duration, near_turn.duration - 1e-3);
  // The thesis reference keeps the nearest turn.
  PlannerOptions thesis;
  thesis.thesis_reference = true;
  const PlanResult reference = GraspPlanner(v, thesis).plan(req);
  ASSERT_TRUE(reference.success) << reference.message;
  EXPECT_LT(std::abs(wrapToPi(reference.grasp_start.yaw - req.initial.yaw) - (reference.grasp_start.yaw - req.initial.yaw)), 1e-9);
}

}  // namespace
}  // namespace quad_grasp_planner
