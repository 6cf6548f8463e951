// rostest client of the full pipeline: waits for the mission's results and asserts, per grasp, that it
// held (pick) or released (place) the target, the ground-truth gripper-to-target error during the
// closure, the RMS tracking error and the final hover error, against the thresholds in ~parameters.
// Then, on the bag the mission recorded: inspect_grasp reads and plots it; `rosbag play` re-latches
// its latched topics for a subscriber that comes late; rviz_snapshot renders it (where RViz is installed
// and ~rviz_snapshot_dir is set).
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <nav_msgs/Path.h>
#include <quad_grasp_msgs/GraspTrajectory.h>
#include <quad_grasp_msgs/MissionResult.h>
#include <quad_grasp_msgs/OnboardStatus.h>
#include <quad_grasp_msgs/PlanGrasp.h>
#include <ros/package.h>
#include <ros/ros.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <tf2_msgs/TFMessage.h>
#include <visualization_msgs/MarkerArray.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <functional>

#include <cstdlib>
#include <cctype>
#include <fstream>
#include <sstream>
#include <map>
#include <mutex>

namespace {

// The recorded bag (~bag) and the number of grasps the scenario flies (~grasps), as the .test file sets them.
struct RecordedMission {
  std::string bag;
  int grasps = 1;
};
RecordedMission recordedMission() {
  ros::NodeHandle pnh("~");
  RecordedMission m;
  pnh.param("bag", m.bag, m.bag);
  pnh.param("grasps", m.grasps, m.grasps);
  return m;
}

TEST(GraspPipeline, EveryGraspHoldsWithinTheErrorBounds) {
  ros::NodeHandle nh, pnh("~");
  int grasps = 1;
  double max_closure = 0.025, max_place = 0.15, max_rms = 0.06, max_final = 0.05, max_saturated = 0.02;
  double max_total = 0.0;  // the maneuver's planned and flown duration (sim time) [s]; 0: not checked
  pnh.param("max_place_error", max_place, max_place);
  pnh.param("grasps", grasps, grasps);
  pnh.param("max_closure_error", max_closure, max_closure);
  pnh.param("max_rms_tracking_error", max_rms, max_rms);
  pnh.param("max_final_hover_error", max_final, max_final);
  pnh.param("max_saturated_time", max_saturated, max_saturated);
  pnh.param("max_total_time", max_total, max_total);
  std::mutex mutex;
  std::map<uint32_t, quad_grasp_msgs::MissionResult> results;
  ros::Subscriber sub = nh.subscribe<quad_grasp_msgs::MissionResult>(
      "/mission/result", 10, [&](const quad_grasp_msgs::MissionResult::ConstPtr& r) {
        std::lock_guard<std::mutex> lock(mutex);
        results[r->grasp] = *r;
      });
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(200.0);
  while (ros::WallTime::now() < give_up) {
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (static_cast<int>(results.size()) >= grasps) break;
      bool failed = false;
      for (const auto& [k, r] : results) failed |= !r.success && r.total_time == 0.0;  // planning failed
      if (failed) break;
    }
    ros::WallDuration(0.05).sleep();
  }
  std::lock_guard<std::mutex> lock(mutex);
  ASSERT_EQ(static_cast<int>(results.size()), grasps) << "mission results received within 200 s wall";
  for (const auto& [k, r] : results) {
    SCOPED_TRACE(r.message);
    EXPECT_TRUE(r.success) << "grasp " << k;
    EXPECT_EQ(r.holding, !r.place) << "grasp " << k << (r.place ? ": released" : ": held");
    // A pick must stay within the gripper's tolerance; a place only has to drop near the point.
    EXPECT_LT(r.max_closure_error, r.place ? max_place : max_closure)
        << "grasp " << k << ": max gripper error during the closure [m]";
    EXPECT_LT(r.rms_tracking_error, max_rms) << "grasp " << k << ": RMS tracking error [m]";
    EXPECT_LT(r.final_hover_error, max_final) << "grasp " << k << ": final hover error [m]";
    // The plans respect the rotor limits (with the controller's margin) for the vehicle that flies
    // each phase, payload included: the commands should not sit at a limit.
    EXPECT_LE(r.saturated_time, max_saturated) << "grasp " << k << ": time at a rotor limit [s]";
    if (max_total > 0.0) EXPECT_LT(r.total_time, max_total) << "grasp " << k << ": the maneuver's duration [s]";
    RecordProperty("grasp" + std::to_string(k) + "_total_s", std::to_string(r.total_time));
    RecordProperty("grasp" + std::to_string(k) + "_closure_error_mm", std::to_string(1e3 * r.max_closure_error));
    RecordProperty("grasp" + std::to_string(k) + "_rms_tracking_mm", std::to_string(1e3 * r.rms_tracking_error));
    RecordProperty("grasp" + std::to_string(k) + "_saturated_ms", std::to_string(1e3 * r.saturated_time));
  }
}

TEST(GraspPipeline, TheRecordedBagIsReadAndPlottedByInspectGrasp) {
  const auto [bag, grasps] = recordedMission();
  ASSERT_FALSE(bag.empty()) << "~bag not set";
  std::string plots;
  ros::NodeHandle("~").param("plots_dir", plots, plots);
  const std::string tool = ros::package::getPath("quad_bringup") + "/scripts/inspect_grasp";
  const std::string command = "/usr/bin/python3 " + tool + " " + bag + " --plots " + plots + " > " + plots + ".txt 2>&1";
  // The mission closes the bag right after its last result: retry until it is readable.
  int status = -1;
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(60.0);
  while (ros::WallTime::now() < give_up) {
    status = std::system(command.c_str());
    if (status == 0) break;
    ros::WallDuration(0.5).sleep();
  }
  std::ifstream report(plots + ".txt");
  const std::string text((std::istreambuf_iterator<char>(report)), std::istreambuf_iterator<char>());
  ASSERT_EQ(status, 0) << text;
  EXPECT_NE(text.find("closure max [mm]"), std::string::npos) << text;
  // One implementation of the figures in effect: inspect_grasp's table agrees with the mission's results
  // in the same bag, to the table's rounding.
  std::map<uint32_t, quad_grasp_msgs::MissionResult> results;
  {
    rosbag::Bag b(bag, rosbag::bagmode::Read);
    for (const rosbag::MessageInstance& m : rosbag::View(b, rosbag::TopicQuery("/mission/result"))) {
      if (const auto r = m.instantiate<quad_grasp_msgs::MissionResult>()) results[r->grasp] = *r;
    }
  }
  ASSERT_EQ(static_cast<int>(results.size()), grasps) << "mission results in " << bag;
  std::istringstream rows(text);
  int compared = 0;
  for (std::string row; std::getline(rows, row);) {
    std::vector<std::string> cells;
    for (size_t a = 0, b; a <= row.size(); a = b + 3) {
      b = row.find(" | ", a);
      if (b == std::string::npos) b = row.size();
      cells.push_back(row.substr(a, b - a));
    }
    if (cells.size() != 10 || !std::isdigit(static_cast<unsigned char>(cells[0][0]))) continue;
    const quad_grasp_msgs::MissionResult& r = results[std::stoul(cells[0])];
    SCOPED_TRACE(row);
    EXPECT_NEAR(std::stod(cells[2]), 1e3 * r.max_closure_error, 0.051) << "closure max [mm]";
    EXPECT_NEAR(std::stod(cells[5]), 1e3 * r.rms_tracking_error, 0.051) << "tracking RMS [mm]";
    EXPECT_NEAR(std::stod(cells[6]), r.saturated_time, 0.00051) << "saturated [s]";
    ++compared;
  }
  EXPECT_EQ(compared, grasps) << text;
  for (int k = 1; k <= grasps; ++k) {
    const std::string png = plots + "/grasp_" + std::to_string(k) + ".png";
    std::ifstream f(png, std::ios::binary);
    char magic[4] = {0, 0, 0, 0};
    f.read(magic, 4);
    EXPECT_EQ(std::string(magic + 1, 3), "PNG") << png;
  }
}

// Waits on `condition` (polled) for at most `wall_timeout` seconds.
bool waitUntil(const std::function<bool()>& condition, double wall_timeout) {
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(wall_timeout);
  while (!condition()) {
    if (ros::WallTime::now() > give_up) return false;
    ros::WallDuration(0.02).sleep();
  }
  return true;
}

// Bag time of the last message on `topic`; 0 when there is none.
double lastBagTime(const std::string& path, const std::string& topic) {
  rosbag::Bag bag(path, rosbag::bagmode::Read);
  double last = 0.0;
  for (const rosbag::MessageInstance& m : rosbag::View(bag, rosbag::TopicQuery(topic))) last = m.getTime().toSec();
  return last;
}

TEST(GraspPipeline, NoFailsafeOnAStaleCommandClock) {
  // Start-up included, the onboard status (latched, sent on every mode change) never reports a failsafe
  // entered on a command seconds old: that was the split-host start-up bug (a command that beat the
  // first IMU sample was timed against 0). A brief one just past the 0.1 s timeout can happen when the
  // two cores are busy with the global planner and the real-time pipeline starves (issue #15, lockstep):
  // counted, not failed.
  const std::string bag = recordedMission().bag;
  ASSERT_FALSE(bag.empty()) << "~bag not set";
  rosbag::Bag b(bag, rosbag::bagmode::Read);
  int tracking = 0, brief = 0;
  double worst_age = 0.0;
  for (const rosbag::MessageInstance& m : rosbag::View(b, rosbag::TopicQuery("/quad/onboard/status"))) {
    const auto status = m.instantiate<quad_grasp_msgs::OnboardStatus>();
    if (!status) continue;
    tracking += status->mode == quad_grasp_msgs::OnboardStatus::MODE_TRACKING;
    if (status->mode != quad_grasp_msgs::OnboardStatus::MODE_FAILSAFE) continue;
    ++brief;
    worst_age = std::max(worst_age, static_cast<double>(status->command_age));
  }
  RecordProperty("failsafe_statuses", std::to_string(brief));
  EXPECT_GT(tracking, 0) << "no TRACKING status in " << bag;
  EXPECT_LT(worst_age, 0.5) << "a failsafe entered on a command " << worst_age << " s old in " << bag;
}

TEST(GraspPipeline, TheBagReplaysItsLatchedTopicsToALateSubscriber) {
  // The README's replay: `rosbag play` first, RViz (or any tool) after it. The plan, the markers, the
  // trajectory and /tf_static are published once each, early in the bag; the late subscriber only gets
  // them if the bag recorded them as latched. Played under /replay: the live pipeline keeps running.
  ros::NodeHandle nh;
  const auto [bag, grasps] = recordedMission();
  ASSERT_FALSE(bag.empty()) << "~bag not set";
  double latest_latched = 0.0;
  for (const char* topic : {"/mission/markers", "/mission/plan", "/quad/trajectory", "/tf_static"}) {
    latest_latched = std::max(latest_latched, lastBagTime(bag, topic));
  }
  ASSERT_GT(latest_latched, 0.0) << "no latched topic in " << bag;
  std::atomic<double> replayed{0.0};
  ros::Subscriber clock_of_replay = nh.subscribe<nav_msgs::Odometry>(
      "/replay/quad/ground_truth/odom", 10, [&](const nav_msgs::Odometry::ConstPtr& m) { replayed = m->header.stamp.toSec(); });
  const std::string pidfile = bag + ".replay.pid";
  const std::string play = "setsid rosbag play -q -p /replay " + bag + " > " + bag + ".replay.log 2>&1 < /dev/null & echo $! > " + pidfile;
  ASSERT_EQ(std::system(play.c_str()), 0) << play;
  const auto stopReplay = [&] {
    std::ifstream f(pidfile);
    int pid = 0;
    if (f >> pid && pid > 0) ::kill(-pid, SIGINT);  // the whole session: the rosbag wrapper and its player
  };
  // Late: subscribe once the replay has moved 1 s past the last latched message.
  const bool past = waitUntil([&] { return replayed > latest_latched + 1.0; }, 60.0);
  if (!past) stopReplay();
  ASSERT_TRUE(past) << "the replay did not pass bag time " << latest_latched + 1.0 << " (reached " << replayed << ")";
  std::mutex mutex;
  visualization_msgs::MarkerArray markers;
  tf2_msgs::TFMessage tf_static;
  std::atomic<int> got_markers{0}, got_tf_static{0}, got_trajectory{0}, got_plan{0}, got_flown{0};
  auto s1 = nh.subscribe<visualization_msgs::MarkerArray>("/replay/mission/markers", 1, [&](const auto& m) {
    std::lock_guard<std::mutex> lock(mutex);
    markers = *m;
    ++got_markers;
  });
  auto s2 = nh.subscribe<tf2_msgs::TFMessage>("/replay/tf_static", 1, [&](const auto& m) {
    std::lock_guard<std::mutex> lock(mutex);
    tf_static = *m;
    ++got_tf_static;
  });
  auto s3 = nh.subscribe<quad_grasp_msgs::GraspTrajectory>("/replay/quad/trajectory", 1, [&](const auto&) { ++got_trajectory; });
  auto s4 = nh.subscribe<quad_grasp_msgs::PlanGraspResponse>("/replay/mission/plan", 1, [&](const auto&) { ++got_plan; });
  auto s5 = nh.subscribe<nav_msgs::Path>("/replay/mission/flown_path", 1, [&](const auto&) { ++got_flown; });
  waitUntil([&] { return got_markers && got_tf_static && got_trajectory && got_plan && got_flown; }, 10.0);
  stopReplay();
  EXPECT_GT(got_markers, 0) << "/mission/markers did not reach a late subscriber";
  EXPECT_GT(got_tf_static, 0) << "/tf_static did not reach a late subscriber";
  EXPECT_GT(got_trajectory, 0) << "/quad/trajectory did not reach a late subscriber";
  EXPECT_GT(got_plan, 0) << "/mission/plan did not reach a late subscriber";
  EXPECT_GT(got_flown, 0) << "/mission/flown_path did not reach a late subscriber";
  std::lock_guard<std::mutex> lock(mutex);
  // The one latched marker message holds every grasp's plan and the vehicle and target models.
  int paths = 0, vehicle = 0, target = 0;
  for (const auto& m : markers.markers) {
    paths += m.ns == "planned_path";
    vehicle += m.ns == "vehicle" && m.frame_locked;
    target += m.ns == "target" && m.frame_locked;
  }
  EXPECT_EQ(paths, grasps) << "planned paths in the late subscriber's marker array";
  EXPECT_GT(vehicle, 0) << "vehicle model markers (frame-locked)";
  EXPECT_EQ(target, 1) << "target model marker (frame-locked)";
  bool gripper_frame = false;
  for (const auto& t : tf_static.transforms) gripper_frame |= t.child_frame_id == "quad/gripper";
  EXPECT_TRUE(gripper_frame) << "/tf_static holds quad/base_link -> quad/gripper";
}

TEST(GraspPipeline, RvizRendersTheReplayedBag) {
  const auto [bag, grasps] = recordedMission();
  std::string out;
  if (!ros::NodeHandle("~").getParam("rviz_snapshot_dir", out) || out.empty()) GTEST_SKIP() << "~rviz_snapshot_dir not set for this scenario";
  if (std::system("command -v rviz > /dev/null && command -v Xvfb > /dev/null") != 0) {
    GTEST_SKIP() << "RViz or Xvfb is not installed (./catkin_ws_setup.sh --with-rviz): snapshot not rendered";
  }
  const std::string pkg = ros::package::getPath("quad_bringup");
  const std::string command = "/usr/bin/python3 " + pkg + "/scripts/rviz_snapshot " + bag + " --out " + out + " > " + out +
                              ".txt 2>&1 && /usr/bin/python3 " + pkg + "/test/check_snapshot.py " + out + "/*_rviz.png >> " +
                              out + ".txt 2>&1";
  const int status = std::system(command.c_str());
  std::ifstream report(out + ".txt");
  const std::string text((std::istreambuf_iterator<char>(report)), std::istreambuf_iterator<char>());
  EXPECT_EQ(status, 0) << text;
  for (int k = 1; k <= grasps; ++k) {
    std::ifstream png(out + "/grasp_" + std::to_string(k) + "_rviz.png");
    EXPECT_TRUE(png.good()) << "snapshot of grasp " << k << "\n" << text;
  }
}

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_grasp_pipeline");
  ros::AsyncSpinner spinner(1);
  spinner.start();
  return RUN_ALL_TESTS();
}
