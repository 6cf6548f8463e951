// rostest: hover under constant m g / 4 commands and the topic rates of DESIGN.md section 3. The rates are
// read from the stamps (capture instants on the sensor's grid), so a loaded machine that drops messages
// in transport does not fail the test: what is received lies on the grid, no more than the rate allows
// and most of it.
#include <geometry_msgs/PoseStamped.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <quad_grasp_msgs/GripperState.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/Imu.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace {

// The stamps per topic between two sim times; callbacks run on two spinner threads.
struct Counter {
  double from = 0.0, to = 0.0;
  std::mutex mutex;
  std::map<std::string, std::vector<double>> stamps;
  void count(const std::string& topic, const ros::Time& stamp) {
    const double t = stamp.toSec();
    std::lock_guard<std::mutex> lock(mutex);
    if (t >= from && t < to) stamps[topic].push_back(t);
  }
};

TEST(SimHover, HoversAndPublishesEveryTopicAtItsRate) {
  ros::NodeHandle nh;
  Counter c;
  c.from = 2.0;
  c.to = 6.0;  // a 4 s window of sim time
  nav_msgs::Odometry last_odom;
  bool have_odom = false;
  double clock = 0.0;
  auto mocap = nh.subscribe<geometry_msgs::PoseStamped>("/quad/mocap/pose", 100,
                                                        [&](const auto& m) { c.count("mocap", m->header.stamp); });
  auto imu = nh.subscribe<sensor_msgs::Imu>("/quad/imu", 100, [&](const auto& m) { c.count("imu", m->header.stamp); });
  auto odom = nh.subscribe<nav_msgs::Odometry>("/quad/ground_truth/odom", 100, [&](const auto& m) {
    c.count("odom", m->header.stamp);
    last_odom = *m;
    have_odom = true;
  });
  auto target = nh.subscribe<nav_msgs::Odometry>("/target/odom", 100,
                                                 [&](const auto& m) { c.count("target", m->header.stamp); });
  auto gripper = nh.subscribe<quad_grasp_msgs::GripperState>(
      "/quad/gripper/state", 100, [&](const auto& m) { c.count("gripper", m->header.stamp); });
  auto clk = nh.subscribe<rosgraph_msgs::Clock>("/clock", 1000, [&](const auto& m) { clock = m->clock.toSec(); });
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(90.0);
  while (clock < c.to + 0.5 && ros::WallTime::now() < give_up) ros::WallDuration(0.001).sleep();
  ASSERT_GE(clock, c.to) << "sim time did not reach " << c.to << " s within 90 s wall";
  const double window = c.to - c.from;
  const std::map<std::string, double> expected = {
      {"mocap", 200.0}, {"imu", 500.0}, {"odom", 200.0}, {"target", 200.0}, {"gripper", 50.0}};
  std::lock_guard<std::mutex> lock(c.mutex);
  for (const auto& [topic, rate] : expected) {
    std::vector<double>& t = c.stamps[topic];
    std::sort(t.begin(), t.end());
    const double n = static_cast<double>(t.size());
    EXPECT_LE(n, rate * window + 1) << topic << ": more messages than its rate allows";
    EXPECT_GE(n, 0.8 * rate * window) << topic << ": " << n << " of " << rate * window << " messages arrived";
    if (topic == "gripper") continue;  // also published on every change: no fixed grid
    double smallest = 1e9;
    for (size_t i = 1; i < t.size(); ++i) {
      const double steps = (t[i] - t[i - 1]) * rate;
      smallest = std::min(smallest, steps);
      EXPECT_NEAR(steps, std::round(steps), 1e-3) << topic << ": stamps off the 1/" << rate << " s grid at " << t[i];
    }
    EXPECT_NEAR(smallest, 1.0, 1e-3) << topic << ": the stamps' spacing is 1 / rate";
  }
  ASSERT_TRUE(have_odom);
  const auto& p = last_odom.pose.pose.position;
  EXPECT_NEAR(p.x, 0.0, 1e-3);
  EXPECT_NEAR(p.y, 4.0, 1e-3);
  EXPECT_NEAR(p.z, 3.0, 1e-3) << "equal forces m g / 4 must hold the hover";
}

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_sim_hover");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  return RUN_ALL_TESTS();
}
