// Replanner (re-planning in flight, the mission's decisions), ROS-free: the gate on target estimates,
// when it asks, what it asks, which answers it drops; and in closed loop with the real planner, a target
// that speeds up after the first plan is met where it really is.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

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

// Re-plans as the mission does (fixed, then local when refused; an answer comes 10 ms after its request,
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
    qgp::PlanResult answer = planner.plan(*req);
    if (!answer.success) {
      req->mode = qgp::PlanMode::kLocal;
      answer = planner.plan(*req);
    }
    if (!answer.success) {
      r.refused();
      continue;
    }
    if (!marker.empty() && answer.message.find(marker) != std::string::npos) ++marked;
    r.answered(t + 0.01, splice, flown(answer));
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
// space has no short departure from the moved closure: the re-plan keeps its grasp instant but departs for
// about 30 s, and is dropped; the old plan misses by half a metre. With the planner's island reshaping
// (PlannerOptions::island_extra_points, the default) the same re-plan departs in about 3 s and the target
// is met where it really is. (The target 2 cm ahead made the island while the loaded departure was
// planned for O_B; for its centre of mass, that geometry has a short departure in the thesis' space.)
TEST_F(ReplannerTest, AfterATurnADepartureIslandIsReshapedAndTheTargetMet) {
  const Eigen::Vector3d at_start(0, -2.96, 0.478), turned(0.34202, 0.93969, 0);
  const qgp::PlanRequest request = demoRequest(at_start);
  const qgp::PlanResult first = qgp::GraspPlanner(vehicle_, options_).plan(request);
  ASSERT_TRUE(first.success) << first.message;
  const double turn = 3.94;
  const auto truth = [&](double t) -> Eigen::Vector3d {
    if (t < turn) return at_start + Eigen::Vector3d(0, t - start_, 0);
    return at_start + Eigen::Vector3d(0, turn - start_, 0) + turned * (t - turn);
  };
  for (const int island_points : {0, 4}) {
    SCOPED_TRACE(island_points);
    qgp::PlannerOptions options = options_;
    options.island_extra_points = island_points;
    const qgp::GraspPlanner planner(vehicle_, options);
    Replanner r{ReplanParams()};
    r.track(request, flown(first), start_);
    const int reshaped = replanUntilCommitted(r, planner, start_, truth,
                                              [&](double t) { return t < turn ? Eigen::Vector3d(0, 1, 0) : turned; },
                                              "the departure was an island");
    const FlownPlan& last = r.flown();
    const double t_g = r.flownStart() + last.grasp_time;
    const double miss = (meetingPoint(last) - truth(t_g)).norm();
    if (island_points == 0) {
      EXPECT_EQ(r.stats().spliced, 0) << "every answer departs for over 20 s: dropped";
      EXPECT_GT(r.stats().dropped + r.stats().failed, 0);
      EXPECT_GT(miss, 0.3) << "the old plan misses";
      continue;
    }
    EXPECT_GE(reshaped, 1);
    EXPECT_GE(r.stats().spliced, 1);
    EXPECT_LT(miss, 0.003) << "the target is met where it really is";
    EXPECT_LT(r.flownStart() + last.duration, start_ + first.totalDuration() + 1.0)
        << "the maneuver ends about when the first plan did";
    double lowest = 1e9;
    for (double t = 0.0; t <= last.duration; t += 0.01) lowest = std::min(lowest, last.body.at(t).position.z());
    EXPECT_GT(lowest, 0.5) << "the body stays well above the floor";
  }
}

}  // namespace
}  // namespace quad_bringup
