// Mission (the mission node's sequencing and measurement), driven through sim time without a master.
#include <gtest/gtest.h>

#include <functional>

#include "quad_bringup/mission.h"

namespace quad_bringup {
namespace {

namespace qgp = quad_grasp_planner;

qgp::ScenarioGrasp grasp(const Eigen::Vector3d& from, const Eigen::Vector3d& to, bool chained, bool place) {
  qgp::ScenarioGrasp g;
  g.request.initial.position = from;
  g.request.final.position = to;
  g.chained = chained;
  g.place = place;
  return g;
}

// A 2 s plan along +y at 1 m/s from `from`, closure over [1.0, 1.2] s, the target on the gripper.
FlownPlan plan(const Eigen::Vector3d& from, const Eigen::Vector3d& r_g_b) {
  FlownPlan p;
  std::vector<quad_se3_controller::ReferenceSample> samples;
  for (int k = 0; k <= 200; ++k) {
    quad_se3_controller::ReferenceSample s;
    s.time = 0.01 * k;
    s.flat.position = from + Eigen::Vector3d(0, s.time, 0);
    samples.push_back(s);
    p.target.push_back({s.time, s.flat.position + r_g_b});
  }
  EXPECT_EQ(p.body.set(samples), "");
  p.grasp_time = 1.0;
  p.grasp_duration = 0.2;
  p.duration = 2.0;
  p.planning_time = 0.05;
  p.closure_class = "vertical";
  return p;
}

// Ground truth along the plan from t0, displaced by `offset`, until `until` [s].
void fly(Mission& m, const FlownPlan& p, double t0, const Eigen::Vector3d& offset, double until) {
  for (double t = t0 - 0.5; t <= until; t += 0.005) {
    m.groundTruth(t, p.body.at(t - t0).position + offset, Eigen::Quaterniond::Identity());
  }
}

TEST(Mission, ChainsGraspsAndSetsThePayloadOfPicksAndPlaces) {
  const qgp::VehicleParams v;
  MissionParams params;
  params.payload_mass = 0.02;
  Mission m({grasp({0, 4, 3}, {0, -4, 3}, false, false), grasp({9, 9, 9}, {1, 1, 3}, true, true)}, v, params);
  EXPECT_EQ(m.request().depart_payload_mass, 0.02) << "a pick departs with the target";
  EXPECT_EQ(m.request().approach_payload_mass, 0.0);
  m.planned(10.0, plan({0, 4, 3}, v.gripperOffsetBody()));
  m.finish();
  ASSERT_EQ(m.index(), 1u);
  EXPECT_TRUE(m.request().initial.position.isApprox(Eigen::Vector3d(0, -4, 3))) << "starts where the pick was planned to end";
  EXPECT_EQ(m.request().approach_payload_mass, 0.02) << "a place arrives with it";
}

TEST(Mission, MeasuresAGraspFlownExactlyAsPlannedAsPerfect) {
  const qgp::VehicleParams v;
  const Eigen::Vector3d start(0, -1, 2);
  Mission m({grasp(start, start + Eigen::Vector3d(0, 2, 0), false, false)}, v, MissionParams());
  const FlownPlan p = plan(start, v.gripperOffsetBody());
  m.planned(10.0, p);
  EXPECT_DOUBLE_EQ(m.startTime(), 10.5);
  EXPECT_DOUBLE_EQ(m.measureAt(), 10.5 + 2.0 + 2.0);
  fly(m, p, m.startTime(), Eigen::Vector3d::Zero(), m.measureAt());
  m.gripperState(true);
  const GraspOutcome o = m.finish();
  EXPECT_TRUE(o.success) << o.message;
  EXPECT_LT(o.max_closure_error, 1e-9);
  EXPECT_LT(o.rms_tracking_error, 1e-9);
  EXPECT_LT(o.final_hover_error, 1e-9);
  EXPECT_NE(o.message.find("SUCCESS (holding)"), std::string::npos) << o.message;
  EXPECT_TRUE(m.finished());
  EXPECT_TRUE(m.allSucceeded());
}

TEST(Mission, AnOffsetFlightShowsInEveryFigureAndAMissedPickFails) {
  const qgp::VehicleParams v;
  const Eigen::Vector3d start(0, -1, 2), offset(0.003, 0, -0.004);  // 5 mm
  Mission m({grasp(start, start + Eigen::Vector3d(0, 2, 0), false, false)}, v, MissionParams());
  const FlownPlan p = plan(start, v.gripperOffsetBody());
  m.planned(0.0, p);
  fly(m, p, m.startTime(), offset, m.measureAt());
  const GraspOutcome o = m.finish();  // not holding
  EXPECT_NEAR(o.max_closure_error, 0.005, 1e-9);
  EXPECT_NEAR(o.rms_tracking_error, 0.005, 1e-9);
  EXPECT_NEAR(o.final_hover_error, 0.005, 1e-9);
  EXPECT_FALSE(o.success);
  EXPECT_FALSE(m.allSucceeded());
}

TEST(Mission, NoGroundTruthIsAFailureWithAReasonNotASentinel) {
  const qgp::VehicleParams v;
  const Eigen::Vector3d start(0, -1, 2);
  Mission m({grasp(start, start, false, false)}, v, MissionParams());
  const FlownPlan p = plan(start, v.gripperOffsetBody());
  m.planned(0.0, p);
  m.gripperState(true);
  // Ground truth up to just before the closure and none after.
  fly(m, p, m.startTime(), Eigen::Vector3d::Zero(), m.startTime() + 0.9);
  const GraspOutcome o = m.finish();
  EXPECT_FALSE(o.success) << "holding, but nothing was measured";
  EXPECT_NE(o.message.find("no ground truth"), std::string::npos) << o.message;
}

// The time at a rotor limit of one grasp's maneuver (over [0.5, 2.5] s), flown as planned, with rotor commands
// at `stamps`, command k at a limit where at_limit(k).
double saturatedTime(const std::vector<double>& stamps, const std::function<bool(size_t)>& at_limit) {
  const qgp::VehicleParams v;
  const Eigen::Vector3d start(0, -1, 2);
  Mission m({grasp(start, start + Eigen::Vector3d(0, 2, 0), false, false)}, v, MissionParams());
  const FlownPlan p = plan(start, v.gripperOffsetBody());
  m.planned(0.0, p);
  for (size_t k = 0; k < stamps.size(); ++k) {
    m.rotorCommand(stamps[k], Eigen::Vector4d(at_limit(k) ? v.max_rotor_force : 2.0, 2.0, 2.0, 2.0));
  }
  fly(m, p, m.startTime(), Eigen::Vector3d::Zero(), m.measureAt());
  return m.finish().saturated_time;
}

TEST(Mission, CountsTimeAtARotorLimitInsideTheManeuverOnly) {
  std::vector<double> stamps;
  for (double t = 0.0; t < 3.0; t += 0.002) stamps.push_back(t);
  // Before the maneuver, then 0.1 s in it.
  const double saturated = saturatedTime(stamps, [&](size_t k) {
    const double t = stamps[k];
    return (t > 0.2 && t < 0.4) || (t > 1.0 && t < 1.1);
  });
  EXPECT_NEAR(saturated, 0.1, 0.005);
}

// Five 2 ms commands at a limit are 10 ms, within a 10 ms bound: the sum of their stamps' differences is
// not left 1e-17 s beyond it.
TEST(Mission, TenMillisecondsAtALimitAreTenNotABitMore) {
  std::vector<double> stamps;
  for (int k = 0; k < 1500; ++k) stamps.push_back(0.3 + 0.002 * k);  // a 500 Hz loop's, as the pipeline's
  const double saturated = saturatedTime(stamps, [](size_t k) { return k >= 400 && k < 405; });
  EXPECT_LE(saturated, 0.010);
  EXPECT_GE(saturated, 0.010);
}

TEST(Mission, APlanningFailureEndsTheMission) {
  Mission m({grasp({0, 0, 1}, {0, 0, 1}, false, false), grasp({0, 0, 1}, {0, 0, 1}, true, false)}, qgp::VehicleParams(),
            MissionParams());
  const GraspOutcome o = m.planningFailed("no feasible plan");
  EXPECT_FALSE(o.success);
  EXPECT_EQ(o.total_time, 0.0);
  EXPECT_NE(o.message.find("planning failed: no feasible plan"), std::string::npos);
  EXPECT_TRUE(m.finished());
  EXPECT_FALSE(m.allSucceeded());
}

}  // namespace
}  // namespace quad_bringup
