// rostest: silence the radio link, expect FAILSAFE within the timeout, a level descent at the failsafe's
// vertical-speed setpoint, and
// TRACKING again once the link is back.
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <quad_grasp_msgs/OnboardStatus.h>
#include <ros/ros.h>
#include <std_srvs/SetBool.h>

#include "quad_se3_controller/ros_conversions.h"

#include <Eigen/Geometry>
#include <atomic>
#include <cmath>
#include <mutex>

namespace {

struct Watch {
  std::mutex mutex;
  int mode = -1;
  double failsafe_stamp = -1.0;  // the onboard loop's own stamp of its first FAILSAFE status [sim s]
  nav_msgs::Odometry odom;
  bool have_odom = false;
};

bool waitUntil(const std::function<bool()>& condition, double wall_timeout) {
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(wall_timeout);
  while (!condition()) {
    if (ros::WallTime::now() > give_up) return false;
    ros::WallDuration(0.002).sleep();
  }
  return true;
}

TEST(OnboardFailsafe, SilentLinkLevelsAndDescendsGently) {
  ros::NodeHandle nh;
  Watch w;
  auto status = nh.subscribe<quad_grasp_msgs::OnboardStatus>("/quad/onboard/status", 10, [&](const auto& m) {
    std::lock_guard<std::mutex> lock(w.mutex);
    if (m->mode == quad_grasp_msgs::OnboardStatus::MODE_FAILSAFE && w.failsafe_stamp < 0.0) {
      w.failsafe_stamp = m->header.stamp.toSec();
    }
    w.mode = m->mode;
  });
  auto odom = nh.subscribe<nav_msgs::Odometry>("/quad/ground_truth/odom", 10, [&](const auto& m) {
    std::lock_guard<std::mutex> lock(w.mutex);
    w.odom = *m;
    w.have_odom = true;
  });
  const auto mode = [&]() {
    std::lock_guard<std::mutex> lock(w.mutex);
    return w.mode;
  };
  ASSERT_TRUE(waitUntil([&] { return mode() == quad_grasp_msgs::OnboardStatus::MODE_TRACKING; }, 60.0))
      << "the onboard loop never started tracking";
  ASSERT_TRUE(ros::service::waitForService("/quad/radio_link/set_enabled", ros::Duration(30.0)));
  ros::Duration(2.0).sleep();  // sim time: settle the hover
  std_srvs::SetBool off;
  off.request.data = false;
  ASSERT_TRUE(ros::service::call("/quad/radio_link/set_enabled", off));
  const double silenced = ros::Time::now().toSec();
  ASSERT_TRUE(waitUntil([&] { return mode() == quad_grasp_msgs::OnboardStatus::MODE_FAILSAFE; }, 30.0));
  {
    // Timed by the onboard loop's own stamp, not by when this test polled.
    std::lock_guard<std::mutex> lock(w.mutex);
    EXPECT_LT(w.failsafe_stamp - silenced, 0.25) << "failsafe within the 100 ms timeout (+ delivery)";
  }
  double z0 = 0.0;
  {
    std::lock_guard<std::mutex> lock(w.mutex);
    z0 = w.odom.pose.pose.position.z;
  }
  double max_tilt = 0.0, last_vz = 0.0, z = z0;
  const double until = ros::Time::now().toSec() + 2.0;
  while (ros::Time::now().toSec() < until && ros::ok()) {
    {
      std::lock_guard<std::mutex> lock(w.mutex);
      const auto& o = w.odom.pose.pose.orientation;
      const Eigen::Quaterniond q(o.w, o.x, o.y, o.z);
      max_tilt = std::max(max_tilt, std::acos(std::clamp((q * Eigen::Vector3d::UnitZ()).z(), -1.0, 1.0)));
      const Eigen::Vector3d v_B(w.odom.twist.twist.linear.x, w.odom.twist.twist.linear.y, w.odom.twist.twist.linear.z);
      last_vz = (q * v_B).z();
      z = w.odom.pose.pose.position.z;
    }
    ros::WallDuration(0.005).sleep();
  }
  EXPECT_LT(max_tilt, 0.15) << "the failsafe keeps the vehicle level [rad]";
  EXPECT_LT(z, z0 - 0.05) << "it descends";
  EXPECT_NEAR(last_vz, -0.3, 0.15) << "descending at failsafe_descent_rate, 0.3 m/s [m/s]";
  std_srvs::SetBool on;
  on.request.data = true;
  ASSERT_TRUE(ros::service::call("/quad/radio_link/set_enabled", on));
  EXPECT_TRUE(waitUntil([&] { return mode() == quad_grasp_msgs::OnboardStatus::MODE_TRACKING; }, 30.0));
}

TEST(ControllerParameters, TheShippedFileHasNoUnknownKeysAndAMisspelledOneIsReported) {
  // controller.yaml as the launch file loaded it into the onboard loop's namespace: every key is read.
  ros::NodeHandle onboard("/quad/onboard_attitude");
  ASSERT_TRUE(onboard.hasParam("kr")) << "controller.yaml not loaded under /quad/onboard_attitude";
  EXPECT_TRUE(quad_se3_controller::warnUnknownControllerKeys(onboard, "test").empty());
  ros::NodeHandle misspelled("/test_misspelled_controller");
  misspelled.setParam("kp", std::vector<double>{1, 1, 1});
  misspelled.setParam("k_omega", std::vector<double>{1, 1, 1});
  EXPECT_EQ(quad_se3_controller::warnUnknownControllerKeys(misspelled, "test"), std::vector<std::string>{"k_omega"});
}

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_onboard_failsafe");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  return RUN_ALL_TESTS();
}
