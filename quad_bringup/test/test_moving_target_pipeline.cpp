// rostest client of the full pipeline flying a target that moves on its own and changes its motion
// after the first plan (DESIGN.md section 3, `meeting: free`). With ~expect_grasp the grasp holds within
// the error bounds, re-planned in flight; without it (replan:=false) it misses, which proves the scenario
// needs the re-planning. From the recorded bag: every splice starts where the trajectory it replaces is
// at its instant (the base station's limits), ~legs legs were flown (a pick-and-place has two), and the
// target estimate follows the ground truth.
#include <gtest/gtest.h>
#include <Eigen/Core>
#include <nav_msgs/Odometry.h>
#include <quad_grasp_msgs/GraspTrajectory.h>
#include <quad_grasp_msgs/MissionResult.h>
#include <ros/ros.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <vector>

namespace {

struct Params {
  std::string bag;
  bool expect_grasp = true;
  double max_closure_error = 0.015, max_saturated_time = 0.01;  // [m], [s]
  double max_splice_position_jump = 0.001, max_splice_velocity_jump = 0.01;  // [m], [m/s]
  int legs = 1;  // the scenario's grasps: every other trajectory is a splice
};

Params params() {
  ros::NodeHandle pnh("~");
  Params p;
  pnh.param("bag", p.bag, p.bag);
  pnh.param("expect_grasp", p.expect_grasp, p.expect_grasp);
  pnh.param("max_closure_error", p.max_closure_error, p.max_closure_error);
  pnh.param("max_saturated_time", p.max_saturated_time, p.max_saturated_time);
  pnh.param("legs", p.legs, p.legs);
  return p;
}

quad_grasp_msgs::MissionResult waitForResult() {
  ros::NodeHandle nh;
  std::mutex mutex;
  std::vector<quad_grasp_msgs::MissionResult> results;
  ros::Subscriber sub = nh.subscribe<quad_grasp_msgs::MissionResult>(
      "/mission/result", 10, [&](const quad_grasp_msgs::MissionResult::ConstPtr& r) {
        std::lock_guard<std::mutex> lock(mutex);
        results.push_back(*r);
      });
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(200.0);
  while (ros::WallTime::now() < give_up) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (!results.empty()) return results.front();
    }
    ros::WallDuration(0.05).sleep();
  }
  ADD_FAILURE() << "no mission result within 200 s wall";
  return quad_grasp_msgs::MissionResult();
}

// A trajectory's flat position and velocity at time t from its start, interpolated as the base station
// does (ReferenceTrajectory: linear in every derivative between samples).
void stateAt(const quad_grasp_msgs::GraspTrajectory& traj, double t, Eigen::Vector3d* p, Eigen::Vector3d* v) {
  const auto& pts = traj.points;
  size_t k = 1;
  while (k + 1 < pts.size() && pts[k].time_from_start.toSec() < t) ++k;
  const auto& a = pts[k - 1];
  const auto& b = pts[k];
  const double ta = a.time_from_start.toSec(), tb = b.time_from_start.toSec();
  const double w = std::clamp((t - ta) / (tb - ta), 0.0, 1.0);
  *p = (1 - w) * Eigen::Vector3d(a.position.x, a.position.y, a.position.z) + w * Eigen::Vector3d(b.position.x, b.position.y, b.position.z);
  *v = (1 - w) * Eigen::Vector3d(a.velocity.x, a.velocity.y, a.velocity.z) + w * Eigen::Vector3d(b.velocity.x, b.velocity.y, b.velocity.z);
}

TEST(MovingTargetPipeline, TheGraspHoldsWithReplanningAndMissesWithout) {
  const Params p = params();
  const quad_grasp_msgs::MissionResult r = waitForResult();
  SCOPED_TRACE(r.message);
  RecordProperty("closure_error_mm", std::to_string(1e3 * r.max_closure_error));
  RecordProperty("replans", std::to_string(r.replans));
  RecordProperty("replan_time_median_ms", std::to_string(1e3 * r.replan_time_median));
  if (p.expect_grasp) {
    EXPECT_TRUE(r.success);
    EXPECT_TRUE(r.holding);
    EXPECT_LE(r.max_closure_error, p.max_closure_error) << "max gripper-to-target error during the closure [m]";
    EXPECT_LE(r.saturated_time, p.max_saturated_time) << "time a commanded rotor force sat at a limit [s]";
    EXPECT_GE(r.replans, 1u) << "the target changed its motion: the flight must have been re-planned";
  } else {
    EXPECT_FALSE(r.holding) << "without re-planning the grasp must miss: else the scenario proves nothing";
    EXPECT_GT(r.max_closure_error, 0.03) << "the miss, beyond the gripper's 30 mm tolerance [m]";
    EXPECT_EQ(r.replans, 0u);
  }
}

TEST(MovingTargetPipeline, EverySpliceStartsOnTheTrajectoryItReplacesAndTheEstimateFollowsTheTruth) {
  // Runs after the first test, which waited for the result: the mission (latched result and all) may be
  // gone by now, so this one only waits for the bag it closed.
  const Params p = params();
  ASSERT_FALSE(p.bag.empty()) << "~bag not set";
  std::vector<quad_grasp_msgs::GraspTrajectory> trajectories;
  std::vector<std::pair<double, Eigen::Vector3d>> truth, estimate;
  // The mission closes the bag right after its result: retry until it opens.
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(60.0);
  for (;;) {
    try {
      rosbag::Bag bag(p.bag, rosbag::bagmode::Read);
      for (const rosbag::MessageInstance& m : rosbag::View(bag)) {
        if (const auto t = m.instantiate<quad_grasp_msgs::GraspTrajectory>()) {
          if (m.getTopic() == "/quad/trajectory") trajectories.push_back(*t);
        } else if (const auto o = m.instantiate<nav_msgs::Odometry>()) {
          const Eigen::Vector3d x(o->pose.pose.position.x, o->pose.pose.position.y, o->pose.pose.position.z);
          if (m.getTopic() == "/target/odom") truth.emplace_back(o->header.stamp.toSec(), x);
          if (m.getTopic() == "/target/estimate") estimate.emplace_back(o->header.stamp.toSec(), x);
        }
      }
      break;
    } catch (const rosbag::BagException& e) {
      ASSERT_LT(ros::WallTime::now(), give_up) << p.bag << ": " << e.what();
      ros::WallDuration(0.5).sleep();
    }
  }
  ASSERT_FALSE(trajectories.empty()) << "no /quad/trajectory in " << p.bag;
  double worst_dp = 0.0, worst_dv = 0.0;
  int legs = 1;
  for (size_t k = 1; k < trajectories.size(); ++k) {
    const auto& old = trajectories[k - 1];
    const auto& now = trajectories[k];
    const double splice = now.header.stamp.toSec() - old.header.stamp.toSec();
    ASSERT_GT(splice, 0.0) << "splice " << k;
    if (splice >= old.duration) {  // stamped after the one before it ended: the next leg, not a splice
      ++legs;
      continue;
    }
    Eigen::Vector3d p_old, v_old;
    stateAt(old, splice, &p_old, &v_old);
    const auto& first = now.points.front();
    worst_dp = std::max(worst_dp, (Eigen::Vector3d(first.position.x, first.position.y, first.position.z) - p_old).norm());
    worst_dv = std::max(worst_dv, (Eigen::Vector3d(first.velocity.x, first.velocity.y, first.velocity.z) - v_old).norm());
  }
  EXPECT_EQ(legs, p.legs) << "legs flown (a trajectory stamped after the end of the one before starts one)";
  RecordProperty("splices", std::to_string(trajectories.size() - legs));
  RecordProperty("worst_splice_jump_mm", std::to_string(1e3 * worst_dp));
  EXPECT_LE(worst_dp, p.max_splice_position_jump) << "position jump at a splice [m]";
  EXPECT_LE(worst_dv, p.max_splice_velocity_jump) << "velocity jump at a splice [m/s]";
  // The estimate against the ground truth at its stamps (truth at 200 Hz, interpolated).
  ASSERT_GT(truth.size(), 10u);
  ASSERT_GT(estimate.size(), 10u) << "no /target/estimate in " << p.bag;
  std::vector<double> errors;
  size_t j = 1;
  for (const auto& [t, x] : estimate) {
    while (j + 1 < truth.size() && truth[j].first < t) ++j;
    const auto& [ta, a] = truth[j - 1];
    const auto& [tb, b] = truth[j];
    if (t < ta || t > tb || tb <= ta) continue;
    errors.push_back((x - (a + (b - a) * (t - ta) / (tb - ta))).norm());
  }
  ASSERT_FALSE(errors.empty());
  std::sort(errors.begin(), errors.end());
  const double median = errors[errors.size() / 2];
  RecordProperty("estimate_error_median_mm", std::to_string(1e3 * median));
  EXPECT_LT(median, 0.002) << "median target-estimate error [m]";
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_moving_target_pipeline");
  ros::NodeHandle nh;
  ros::AsyncSpinner spinner(1);
  spinner.start();
  return RUN_ALL_TESTS();
}
