// rostest client of the full pipeline: waits for the mission's results and asserts, per grasp, that it
// held (pick) or released (place) the target, the ground-truth gripper-to-target error during the
// closure, the RMS tracking error and the final hover error, against the thresholds in ~parameters.
#include <gtest/gtest.h>
#include <quad_grasp_msgs/MissionResult.h>
#include <ros/ros.h>

#include <ros/package.h>

#include <cstdlib>
#include <fstream>
#include <map>
#include <mutex>

namespace {

TEST(GraspPipeline, EveryGraspHoldsWithinTheErrorBounds) {
  ros::NodeHandle nh, pnh("~");
  int grasps = 1;
  double max_closure = 0.025, max_place = 0.15, max_rms = 0.06, max_final = 0.05, max_saturated = 0.02;
  pnh.param("max_place_error", max_place, max_place);
  pnh.param("grasps", grasps, grasps);
  pnh.param("max_closure_error", max_closure, max_closure);
  pnh.param("max_rms_tracking_error", max_rms, max_rms);
  pnh.param("max_final_hover_error", max_final, max_final);
  pnh.param("max_saturated_time", max_saturated, max_saturated);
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
    RecordProperty("grasp" + std::to_string(k) + "_closure_error_mm", std::to_string(1e3 * r.max_closure_error));
    RecordProperty("grasp" + std::to_string(k) + "_rms_tracking_mm", std::to_string(1e3 * r.rms_tracking_error));
    RecordProperty("grasp" + std::to_string(k) + "_saturated_ms", std::to_string(1e3 * r.saturated_time));
  }
}

TEST(GraspPipeline, TheRecordedBagIsReadAndPlottedByInspectGrasp) {
  ros::NodeHandle pnh("~");
  std::string bag, plots;
  int grasps = 1;
  pnh.param("bag", bag, bag);
  pnh.param("plots_dir", plots, plots);
  pnh.param("grasps", grasps, grasps);
  ASSERT_FALSE(bag.empty()) << "~bag not set";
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
  for (int k = 1; k <= grasps; ++k) {
    const std::string png = plots + "/grasp_" + std::to_string(k) + ".png";
    std::ifstream f(png, std::ios::binary);
    char magic[4] = {0, 0, 0, 0};
    f.read(magic, 4);
    EXPECT_EQ(std::string(magic + 1, 3), "PNG") << png;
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
