// Replanner (re-planning in flight, the mission's decisions), ROS-free: the gate on target estimates,
// when it asks, what it asks, which answers it drops; and in closed loop with the real planner, a target
// that speeds up after the first plan is met where it really is.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>
#include <utility>

#include "quad_bringup/mission_flight.h"
#include "quad_bringup/replanner.h"

namespace quad_bringup {
namespace {

namespace qgp = quad_grasp_planner;

// The plan as the mission flies it (what ros_conversions' fromMsg makes of the response).
FlownPlan flown(const qgp::PlanResult& r) {
  FlownPlan p;
  std::vector<quad_se3_controller::ReferenceSample> samples;
  for (const qgp::TrajectorySample& s : r.samples) {
    quad_se3_controller::ReferenceSample x;
    x.time = s.time;
    x.flat = s.flat;
    x.phase = static_cast<int>(s.phase);
    samples.push_back(x);
    p.target.push_back({s.time, s.target_position});
  }
  EXPECT_EQ(p.body.set(samples), "");
  p.grasp_time = r.graspTime();
  p.grasp_duration = r.grasp_duration;
  p.duration = r.totalDuration();
  p.planning_time = r.planning_time;
  p.message = r.message;
  p.sample_period = r.sample_period;
  p.closure = r.closure;
  p.depart_shape = r.depart.freeShape();
  return p;
}

// The default demo: hover at (0, 4, 3) -> (0, -4, 3), the target at 1 m/s along y, a pick (20 g).
qgp::PlanRequest demoRequest(const Eigen::Vector3d& target_at_start) {
  qgp::PlanRequest r;
  r.initial.position = Eigen::Vector3d(0, 4, 3);
  r.final.position = Eigen::Vector3d(0, -4, 3);
  r.initial.yaw = r.final.yaw = -0.75 * M_PI;
  r.target_position = target_at_start;
  r.target_velocity = Eigen::Vector3d(0, 1, 0);
  r.meeting = qgp::Meeting::kFree;
  r.depart_payload_mass = 0.02;
  return r;
}

TargetObservation observe(double t, const Eigen::Vector3d& p, const Eigen::Vector3d& v, double sigma_v = 0.003) {
  TargetObservation o;
  o.stamp = t;
  o.position = p;
  o.velocity = v;
  o.position_variance = 3e-6;
  o.velocity_variance = 3 * sigma_v * sigma_v;
  return o;
}

// Re-plans as the mission does (Replanner::ask: fixed, then local; an answer comes 10 ms after its request,
// and a late or far one is dropped) from `start` at 100 Hz of sim time until re-planning ends, the target
// estimate exact. Returns how many answers had `marker` in their message.
int replanUntilCommitted(Replanner& r, const qgp::GraspPlanner& planner, double start,
                         const std::function<Eigen::Vector3d(double)>& truth,
                         const std::function<Eigen::Vector3d(double)>& velocity, const std::string& marker = "") {
  int marked = 0;
  for (double t = start; r.tracking(); t += 0.01) {
    r.estimateReceived(observe(t, truth(t), velocity(t)));
    double splice = 0.0;
    std::optional<qgp::PlanRequest> req = r.due(t, &splice);
    if (!req) continue;
    FlownPlan answer;
    const std::string refused = r.ask(
        *req, splice,
        [&](const qgp::PlanRequest& q, FlownPlan* p) {
          const qgp::PlanResult a = planner.plan(q);
          if (a.success) *p = flown(a);
          return a.success ? std::string() : a.message;
        },
        &answer);
    if (!refused.empty()) {
      r.refused();
      continue;
    }
    if (!marker.empty() && answer.message.find(marker) != std::string::npos) ++marked;
    r.answered(t + 0.01, splice, answer);
    if (t > 60.0) {
      ADD_FAILURE() << "re-planning did not end";
      break;
    }
  }
  return marked;
}

class ReplannerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    options_.rotor_force_margin = 1.0;
    options_.time_budget = 1e9;
    request_ = demoRequest(Eigen::Vector3d(0, -3.0, 0.478));
    const qgp::PlanResult first = qgp::GraspPlanner(vehicle_, options_).plan(request_);
    ASSERT_TRUE(first.success) << first.message;
    plan_ = flown(first);
  }
  qgp::VehicleParams vehicle_;
  qgp::PlannerOptions options_;
  qgp::PlanRequest request_;
  FlownPlan plan_;
  const double start_ = 2.0;  // the maneuver's start [s]
};

TEST_F(ReplannerTest, RejectsNonFiniteJumpingAndStaleEstimates) {
  Replanner r{ReplanParams()};
  const Eigen::Vector3d v(0, 1, 0);
  EXPECT_EQ(r.estimateReceived(observe(1.0, Eigen::Vector3d(0, -4, 0.478), v)), "");
  EXPECT_NE(r.estimateReceived(observe(1.005, Eigen::Vector3d(NAN, 0, 0), v)).find("non-finite"), std::string::npos);
  const std::string jump = r.estimateReceived(observe(1.005, Eigen::Vector3d(0, -1, 0.478), v));  // 3 m off
  EXPECT_NE(jump.find("from the previous one's prediction"), std::string::npos) << jump;
  EXPECT_NE(r.estimateReceived(observe(0.9, Eigen::Vector3d(0, -4.1, 0.478), v)).find("not newer"), std::string::npos);
  ASSERT_TRUE(r.estimate(1.1));
  EXPECT_EQ(r.estimate(1.1)->position, Eigen::Vector3d(0, -4, 0.478)) << "nothing rejected reached the estimate";
  EXPECT_FALSE(r.estimate(1.25)) << "older than 0.2 s: stale, no plan is made from it";
  // A new track's first samples: its velocity is not known yet (the split-host start-up planned from one).
  Replanner fresh{ReplanParams()};
  EXPECT_EQ(fresh.estimateReceived(observe(1.0, Eigen::Vector3d(0, -4, 0.478), Eigen::Vector3d::Zero(), 2.0)), "");
  EXPECT_FALSE(fresh.estimate(1.0)) << "a velocity uncertain by 3.5 m/s makes no plan";
}

TEST_F(ReplannerTest, AsksOnlyWhenTheFlownPlanMissesAndNeverWithinTheCommitTime) {
  ReplanParams params;
  Replanner r(params);
  r.track(request_, plan_, start_);
  double splice = 0.0;
  const Eigen::Vector3d v(0, 1, 0), at_start(0, -3.0, 0.478);
  // The target as planned: checked at 10 Hz, nothing asked.
  int asked = 0;
  for (double t = start_; t < start_ + 1.0; t += 0.01) {
    r.estimateReceived(observe(t, at_start + v * (t - start_), v));
    asked += r.due(t, &splice).has_value();
  }
  EXPECT_EQ(asked, 0);
  EXPECT_GE(r.stats().checks, 9);
  EXPECT_LE(r.stats().checks, 11);
  // It speeds up (a new estimate says 1.3 m/s): asked, from the flown plan's own sample at the splice.
  const double t = start_ + 1.1;  // the next check is due
  r.estimateReceived(observe(t, at_start + v * 1.0, Eigen::Vector3d(0, 1.3, 0)));
  const std::optional<qgp::PlanRequest> req = r.due(t, &splice);
  ASSERT_TRUE(req);
  EXPECT_GE(splice, t + params.splice_lead - 1e-9);
  const double k = (splice - start_) / plan_.sample_period;
  EXPECT_NEAR(k, std::round(k), 1e-9) << "on the flown plan's sample grid";
  const qgp::FlatOutput at = plan_.body.at(splice - start_);
  EXPECT_LT((req->initial.position - at.position).norm(), 1e-9);
  EXPECT_LT((req->initial.velocity - at.velocity).norm(), 1e-9);
  EXPECT_LT((req->initial.jerk - at.jerk).norm(), 1e-9);
  EXPECT_EQ(req->meeting, qgp::Meeting::kFree);
  EXPECT_EQ(req->mode, qgp::PlanMode::kFixed);
  EXPECT_NEAR(req->grasp_time_guess, plan_.grasp_time - (splice - start_), 1e-12);
  EXPECT_EQ(req->max_evaluations, params.replan_evaluations) << "a budget in evaluations (lockstep's)";
  EXPECT_EQ(req->time_budget, 0.0) << "the planner's wall budget stays only as a backstop";
  ReplanParams wall = params;
  wall.replan_evaluations = 0;  // real time: the answer must come before its splice
  Replanner timed(wall);
  timed.track(request_, plan_, start_);
  timed.estimateReceived(observe(t, at_start + v * 1.0, Eigen::Vector3d(0, 1.3, 0)));
  const std::optional<qgp::PlanRequest> timed_req = timed.due(t, &splice);
  ASSERT_TRUE(timed_req);
  EXPECT_EQ(timed_req->time_budget, wall.replan_budget);
  EXPECT_EQ(timed_req->max_evaluations, 0);
  EXPECT_LT((req->target_position - (at_start + v * 1.0 + Eigen::Vector3d(0, 1.3, 0) * (splice - t))).norm(), 1e-9);
  EXPECT_FALSE(r.due(t + 0.05, &splice)) << "at most replan_rate";
  // Within the commit time of t_g it stops for good.
  const double late = start_ + plan_.grasp_time - params.commit_time;
  r.estimateReceived(observe(late, at_start + v * (late - start_) + Eigen::Vector3d(0, 0.5, 0), Eigen::Vector3d(0, 1.3, 0)));
  EXPECT_FALSE(r.due(late, &splice));
  EXPECT_FALSE(r.tracking());
}

// A re-plan carries the flown plan's departure shape (extra control points) as its guess.
TEST_F(ReplannerTest, PassesTheFlownDeparturesShapeAsTheGuess) {
  FlownPlan shaped = plan_;
  shaped.depart_shape.duration = 2.5;
  shaped.depart_shape.interior = qgp::TransferTrajectory::InteriorPoints::Constant(2, 3, 1.5);
  Replanner r{ReplanParams()};
  r.track(request_, shaped, start_);
  const double t = start_ + 1.1;
  r.estimateReceived(observe(t, Eigen::Vector3d(0, -2.0, 0.478), Eigen::Vector3d(0, 1.3, 0)));
  double splice = 0.0;
  const std::optional<qgp::PlanRequest> req = r.due(t, &splice);
  ASSERT_TRUE(req);
  EXPECT_EQ(req->depart_guess.duration, 2.5);
  EXPECT_EQ(req->depart_guess.interior, shaped.depart_shape.interior);
}

TEST_F(ReplannerTest, DropsLateJumpingFarAndHastyAnswersAndARefusalKeepsTheLastGoodPlan) {
  Replanner r{ReplanParams()};
  r.track(request_, plan_, start_);
  FlownPlan other = plan_;  // the same plan, as if re-planned from t = 0 (so it does not start on the flown one)
  EXPECT_NE(r.answered(3.0, 2.9, plan_).find("after its splice"), std::string::npos);
  EXPECT_NE(r.answered(3.0, 3.1, other).find("from the flown plan"), std::string::npos);
  // One that starts on the flown plan but grasps within commit_time of its splice (a re-plan that moved
  // the meeting earlier): the gripper would have no time to settle.
  FlownPlan hasty = plan_;
  hasty.grasp_time = 0.5 * ReplanParams().commit_time;
  EXPECT_NE(r.answered(start_ - 0.1, start_, hasty).find("within commit_time"), std::string::npos);
  r.refused();
  EXPECT_EQ(r.stats().dropped, 3);
  EXPECT_EQ(r.stats().failed, 1);
  EXPECT_EQ(r.stats().spliced, 0);
  EXPECT_DOUBLE_EQ(r.flownStart(), start_) << "the last good plan is still flown";
  EXPECT_EQ(r.flown().duration, plan_.duration);
}

// Which answer ask() keeps, the planner's answers scripted (the flown plan's, with the maneuver's end moved):
// a fixed answer within reoptimise_shift is kept as it is; one refused, or moving the flown plan by more,
// is asked again in local mode and the one that moves it less kept, with both calls' planning time; a
// local request is asked once.
TEST_F(ReplannerTest, AsksInLocalModeWhenTheFixedAnswerIsRefusedOrMovesTheManeuversEnd) {
  Replanner r{ReplanParams()};
  r.track(request_, plan_, start_);
  const double splice = start_;  // the answers below start where the flown plan does
  const auto answer = [&](double later, double planning) {
    FlownPlan p = plan_;
    p.duration += later;
    p.planning_time = planning;
    return p;
  };
  struct Case {
    const char* what;
    std::string fixed_refusal;
    double fixed_later;  // the fixed answer's end moved by this [s]
    std::string local_refusal;
    double local_later;
    qgp::PlanMode kept;  // whose plan ask() returns (kFixed for the fixed answer)
    int calls;
  };
  const Case cases[] = {
      {"fixed within reoptimise_shift", "", 0.5, "", 0.0, qgp::PlanMode::kFixed, 1},
      {"fixed refused", "no feasible plan", 0.0, "", 0.2, qgp::PlanMode::kLocal, 2},
      {"fixed 6 s longer", "", 6.0, "", 0.3, qgp::PlanMode::kLocal, 2},
      {"fixed 6 s longer, local refused", "", 6.0, "no feasible plan", 0.0, qgp::PlanMode::kFixed, 2},
      {"fixed 2 s longer, local 4 s", "", 2.0, "", 4.0, qgp::PlanMode::kFixed, 2},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.what);
    int calls = 0;
    const Replanner::PlanCall call = [&](const qgp::PlanRequest& q, FlownPlan* p) {
      ++calls;
      const bool fixed = q.mode == qgp::PlanMode::kFixed;
      *p = answer(fixed ? c.fixed_later : c.local_later, fixed ? 0.01 : 0.03);
      p->message = fixed ? "fixed" : "local";
      return fixed ? c.fixed_refusal : c.local_refusal;
    };
    qgp::PlanRequest req = request_;
    req.mode = qgp::PlanMode::kFixed;
    FlownPlan kept;
    EXPECT_EQ(r.ask(req, splice, call, &kept), "");
    EXPECT_EQ(calls, c.calls);
    EXPECT_EQ(kept.message, c.kept == qgp::PlanMode::kFixed ? "fixed" : "local");
    EXPECT_DOUBLE_EQ(kept.planning_time, c.calls == 1 ? 0.01 : 0.04) << "the latency is both calls'";
    EXPECT_NEAR(kept.duration - plan_.duration, c.kept == qgp::PlanMode::kFixed ? c.fixed_later : c.local_later, 1e-9);
  }
  int calls = 0;
  const Replanner::PlanCall refuse = [&](const qgp::PlanRequest&, FlownPlan* p) {
    ++calls;
    p->planning_time = 0.02;
    return std::string("no feasible plan");
  };
  FlownPlan kept;
  qgp::PlanRequest req = request_;
  req.mode = qgp::PlanMode::kFixed;
  EXPECT_EQ(r.ask(req, splice, refuse, &kept), "no feasible plan");
  EXPECT_EQ(calls, 2);
  EXPECT_DOUBLE_EQ(kept.planning_time, 0.04);
  req.mode = qgp::PlanMode::kLocal;
  EXPECT_EQ(r.ask(req, splice, refuse, &kept), "no feasible plan");
  EXPECT_EQ(calls, 3) << "a local request is asked once";
  // The 6 s longer fixed answer is what answered() would drop; shift() says by how much it moves.
  EXPECT_DOUBLE_EQ(r.shift(splice, answer(6.0, 0.0)), 6.0);
  EXPECT_NE(r.answered(splice - 0.1, splice, answer(6.0, 0.0)).find("maneuver's end"), std::string::npos);
}

// A world keeps its last two answers (ask() may fly the first of two), by the numbers it gave them.
TEST(RecentAnswersTest, KeepsTheLastTwoByNumber) {
  RecentAnswers<std::string> answers;
  EXPECT_EQ(answers.find(0), nullptr);
  EXPECT_EQ(answers.find(-1), nullptr) << "a plan no world numbered";
  const int a = answers.add("fixed"), b = answers.add("local");
  ASSERT_NE(answers.find(a), nullptr);
  EXPECT_EQ(*answers.find(a), "fixed");
  EXPECT_EQ(*answers.find(b), "local");
  const int c = answers.add("next");
  EXPECT_EQ(answers.find(a), nullptr) << "older than the last two";
  EXPECT_EQ(*answers.find(b), "local");
  EXPECT_EQ(*answers.find(c), "next");
}

// Closed loop with the real planner: the first plan, then the target speeds up to 1.3 m/s 1.5 s before
// its grasp, measured exactly; re-plan as the mission does until the commit time.
TEST_F(ReplannerTest, ReplansMeetTheTargetWhereItReallyIsAfterItSpeedsUp) {
  ReplanParams params;
  Replanner r(params);
  r.track(request_, plan_, start_);
  const qgp::GraspPlanner planner(vehicle_, options_);
  const double change = start_ + plan_.grasp_time - 1.5;
  const Eigen::Vector3d at_start(0, -3.0, 0.478);
  const auto truth = [&](double t) -> Eigen::Vector3d {
    return t < change ? at_start + Eigen::Vector3d(0, t - start_, 0)
                      : at_start + Eigen::Vector3d(0, change - start_ + 1.3 * (t - change), 0);
  };
  replanUntilCommitted(r, planner, start_, truth, [&](double t) { return Eigen::Vector3d(0, t < change ? 1.0 : 1.3, 0); });
  EXPECT_GE(r.stats().spliced, 1);
  RecordProperty("spliced", r.stats().spliced);
  RecordProperty("dropped", r.stats().dropped);
  const FlownPlan& last = r.flown();
  const double t_g = r.flownStart() + last.grasp_time;
  // Where the plan meets the target, and where the target really is then.
  EXPECT_LT((meetingPoint(last) - truth(t_g)).norm(), 0.003) << "t_g " << t_g << " s, " << r.stats().spliced
                                                             << " splices";
}

// Closed loop with the real planner, the moving_target_turns scenario: the target turns by 20 degrees
// (to +x) at t = 3.94 s. For this first plan (the target 4 cm ahead of the demo's), the thesis' transfer
// space has no short departure from the moved closure: the fixed-mode re-plan keeps its grasp instant but
// departs for about 30 s, and would be dropped, the old plan missing by half a metre. Two things each
// meet the target where it really is, the maneuver ending about when the first plan's did: the
// planner's island reshaping (PlannerOptions::island_extra_points) departs from the same closure in about
// 3 s, and the mission's re-optimisation (Replanner::ask: a fixed answer that moves the maneuver's end by
// more than reoptimise_shift is asked again in local mode) finds a closure with a short departure. (The
// target 2 cm ahead made the island while the loaded departure was planned for O_B; for its centre of
// mass, that geometry has a short departure in the thesis' space.)
TEST_F(ReplannerTest, AfterATurnADepartureIslandIsReshapedOrTheClosureReoptimisedAndTheTargetMet) {
  const Eigen::Vector3d at_start(0, -2.96, 0.478), turned(0.34202, 0.93969, 0);
  const qgp::PlanRequest request = demoRequest(at_start);
  const qgp::PlanResult first = qgp::GraspPlanner(vehicle_, options_).plan(request);
  ASSERT_TRUE(first.success) << first.message;
  const double turn = 3.94;
  const auto truth = [&](double t) -> Eigen::Vector3d {
    if (t < turn) return at_start + Eigen::Vector3d(0, t - start_, 0);
    return at_start + Eigen::Vector3d(0, turn - start_, 0) + turned * (t - turn);
  };
  const double never = 1e9;  // reoptimise_shift: a fixed answer is never asked again
  for (const auto& [island_points, reoptimise_shift] : {std::pair{0, never}, {4, never}, {0, 1.0}, {4, 1.0}}) {
    SCOPED_TRACE("island_extra_points " + std::to_string(island_points) + ", reoptimise_shift " +
                 std::to_string(reoptimise_shift));
    qgp::PlannerOptions options = options_;
    options.island_extra_points = island_points;
    const qgp::GraspPlanner planner(vehicle_, options);
    ReplanParams params;
    params.reoptimise_shift = reoptimise_shift;
    Replanner r(params);
    r.track(request, flown(first), start_);
    const bool reshaping = island_points > 0, reoptimising = reoptimise_shift < never;
    const int marked = replanUntilCommitted(r, planner, start_, truth,
                                            [&](double t) { return t < turn ? Eigen::Vector3d(0, 1, 0) : turned; },
                                            reshaping ? "the departure was an island" : "local plan");
    const FlownPlan& last = r.flown();
    const double t_g = r.flownStart() + last.grasp_time;
    const double miss = (meetingPoint(last) - truth(t_g)).norm();
    if (!reshaping && !reoptimising) {
      EXPECT_EQ(r.stats().spliced, 0) << "every answer departs for over 20 s: dropped";
      EXPECT_GT(r.stats().dropped + r.stats().failed, 0);
      EXPECT_GT(miss, 0.3) << "the old plan misses";
      continue;
    }
    EXPECT_GE(marked, 1) << (reshaping ? "a reshaped departure island flown" : "a local re-plan flown");
    EXPECT_GE(r.stats().spliced, 1);
    EXPECT_LT(miss, 0.003) << "the target is met where it really is";
    // (The re-optimised closure departs for a second longer than the first plan's.)
    EXPECT_LT(r.flownStart() + last.duration, start_ + first.totalDuration() + (reshaping ? 1.0 : 1.5))
        << "the maneuver ends about when the first plan did";
    RecordProperty("end_after_first_" + std::to_string(island_points) + (reoptimising ? "_reoptimised" : ""),
                   std::to_string(r.flownStart() + last.duration - start_ - first.totalDuration()));
    double lowest = 1e9;
    for (double t = 0.0; t <= last.duration; t += 0.01) lowest = std::min(lowest, last.body.at(t).position.z());
    EXPECT_GT(lowest, 0.5) << "the body stays well above the floor";
  }
}

}  // namespace
}  // namespace quad_bringup
