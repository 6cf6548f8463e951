// rostest: kill the base station (SIGKILL, as a crash would) while the vehicle flies the default
// maneuver, at the instant ~kill_at names on the first plan received: `fastest_descent` (the approach's
// fastest downward speed) or `closure` (the middle of the closure, the gripper at the target's height);
// or ~kill_after seconds into the maneuver. The vehicle side keeps running, the onboard failsafe lands it:
// within 1 s of entering the failsafe the vertical speed is within 0.5 m/s of the 0.3 m/s descent, the
// tilt stays below 0.3 rad, and it touches down (body or gripper) at <= 0.5 m/s.
#include <XmlRpcClient.h>
#include <geometry_msgs/Vector3Stamped.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <quad_grasp_msgs/GraspTrajectory.h>
#include <quad_grasp_msgs/OnboardStatus.h>
#include <ros/master.h>
#include <ros/network.h>
#include <ros/ros.h>
#include <signal.h>

#include <Eigen/Geometry>
#include <atomic>
#include <cmath>
#include <mutex>
#include <string>

namespace {

bool waitUntil(const std::function<bool()>& condition, double wall_timeout) {
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(wall_timeout);
  while (!condition()) {
    if (ros::WallTime::now() > give_up) return false;
    ros::WallDuration(0.005).sleep();
  }
  return true;
}

// The process id of a node, from its own XML-RPC server (getPid of the ROS slave API).
int nodePid(const std::string& node) {
  XmlRpc::XmlRpcValue args, result, payload;
  args[0] = ros::this_node::getName();
  args[1] = node;
  if (!ros::master::execute("lookupNode", args, result, payload, false) || int(result[0]) != 1) return -1;
  const std::string uri = result[2];
  std::string host, path;
  uint32_t port = 0;
  if (!ros::network::splitURI(uri, host, port)) return -1;
  XmlRpc::XmlRpcClient client(host.c_str(), static_cast<int>(port), "/");
  XmlRpc::XmlRpcValue request, response;
  request[0] = ros::this_node::getName();
  if (!client.execute("getPid", request, response) || response.getType() != XmlRpc::XmlRpcValue::TypeArray ||
      int(response[0]) != 1) {
    return -1;
  }
  return int(response[2]);
}

struct Watch {
  std::mutex mutex;
  int mode = -1;
  double failsafe_since = -1.0;   // sim time the onboard loop entered its failsafe
  double worst_speed_error = 0.0; // |v_z + 0.3| from 1 s after that, while airborne [m/s]
  double worst_tilt = 0.0;        // from 0.5 s after that [rad]
  double touchdown_speed = -1.0;  // first touchdown after the kill [m/s]
  double killed_at = -1.0;
  double last_odom = 0.0;
};

TEST(FailsafeLanding, KillingTheBaseStationMidManeuverLandsTheVehicleSoftly) {
  ros::NodeHandle nh, pnh("~");
  double kill_after = -1.0;
  std::string kill_at;
  pnh.param("kill_after", kill_after, kill_after);
  pnh.param("kill_at", kill_at, kill_at);
  ASSERT_TRUE(kill_at == "fastest_descent" || kill_at == "closure" || (kill_at.empty() && kill_after >= 0.0))
      << "~kill_at must be fastest_descent or closure, or ~kill_after >= 0 [s]";
  Watch w;
  std::atomic<double> kill_time{-1.0};
  double descent = 0.0;  // the plan's vertical speed at the kill [m/s]
  ros::Subscriber traj = nh.subscribe<quad_grasp_msgs::GraspTrajectory>(
      "/quad/trajectory", 1, [&](const quad_grasp_msgs::GraspTrajectory::ConstPtr& m) {
        if (kill_time >= 0.0 || m->points.empty()) return;
        // The first plan: it starts at its stamp (the mission's start time; zero: on receipt + start_delay).
        const double t0 = m->header.stamp.isZero() ? ros::Time::now().toSec() + 0.5 : m->header.stamp.toSec();
        double at = kill_after;
        if (kill_at == "closure") at = m->grasp_time + 0.5 * m->grasp_duration;
        if (kill_at == "fastest_descent") {
          double v_min = 0.0;
          for (const auto& p : m->points) {
            if (p.phase == quad_grasp_msgs::TrajectoryPoint::PHASE_APPROACH && p.velocity.z < v_min) {
              v_min = p.velocity.z;
              at = p.time_from_start.toSec();
            }
          }
        }
        const size_t k = std::min(m->points.size() - 1, static_cast<size_t>(std::max(0.0, at / m->sample_period)));
        descent = m->points[k].velocity.z;
        kill_time = t0 + at;
      });
  ros::Subscriber status = nh.subscribe<quad_grasp_msgs::OnboardStatus>(
      "/quad/onboard/status", 10, [&](const quad_grasp_msgs::OnboardStatus::ConstPtr& m) {
        std::lock_guard<std::mutex> lock(w.mutex);
        if (m->mode == quad_grasp_msgs::OnboardStatus::MODE_FAILSAFE && w.mode != m->mode && w.killed_at > 0.0) {
          w.failsafe_since = m->header.stamp.toSec();
        }
        w.mode = m->mode;
      });
  ros::Subscriber odom = nh.subscribe<nav_msgs::Odometry>(
      "/quad/ground_truth/odom", 50, [&](const nav_msgs::Odometry::ConstPtr& m) {
        std::lock_guard<std::mutex> lock(w.mutex);
        const double t = m->header.stamp.toSec();
        w.last_odom = t;
        if (w.failsafe_since < 0.0 || w.touchdown_speed >= 0.0) return;
        const Eigen::Quaterniond q(m->pose.pose.orientation.w, m->pose.pose.orientation.x,
                                   m->pose.pose.orientation.y, m->pose.pose.orientation.z);
        const Eigen::Vector3d v_W = q * Eigen::Vector3d(m->twist.twist.linear.x, m->twist.twist.linear.y,
                                                        m->twist.twist.linear.z);
        const double tilt = std::acos(std::clamp((q * Eigen::Vector3d::UnitZ()).z(), -1.0, 1.0));
        if (t > w.failsafe_since + 0.5) w.worst_tilt = std::max(w.worst_tilt, tilt);
        if (t > w.failsafe_since + 1.0) w.worst_speed_error = std::max(w.worst_speed_error, std::abs(v_W.z() + 0.3));
      });
  ros::Subscriber touchdown = nh.subscribe<geometry_msgs::Vector3Stamped>(
      "/quad/sim/touchdown", 10, [&](const geometry_msgs::Vector3Stamped::ConstPtr& m) {
        std::lock_guard<std::mutex> lock(w.mutex);
        if (w.killed_at > 0.0 && w.touchdown_speed < 0.0) w.touchdown_speed = -m->vector.z;
      });

  ASSERT_TRUE(waitUntil([&] { return kill_time >= 0.0; }, 120.0)) << "no trajectory from the mission";
  ASSERT_TRUE(waitUntil([&] { return ros::Time::now().toSec() >= kill_time; }, 60.0));
  RecordProperty("kill_time", std::to_string(kill_time));
  RecordProperty("planned_vertical_speed_at_kill", std::to_string(descent));
  if (kill_at == "fastest_descent") EXPECT_LT(descent, -1.0) << "the kill falls where the plan descends fast [m/s]";
  const int pid = nodePid("/quad/base_station");
  ASSERT_GT(pid, 0) << "no pid for /quad/base_station";
  {
    std::lock_guard<std::mutex> lock(w.mutex);
    w.killed_at = ros::Time::now().toSec();
  }
  ASSERT_EQ(kill(pid, SIGKILL), 0);

  ASSERT_TRUE(waitUntil([&] {
    std::lock_guard<std::mutex> lock(w.mutex);
    return w.touchdown_speed >= 0.0;
  }, 90.0)) << "no touchdown after the kill";
  std::lock_guard<std::mutex> lock(w.mutex);
  ASSERT_GT(w.failsafe_since, 0.0) << "the onboard loop never entered its failsafe";
  EXPECT_LT(w.failsafe_since - w.killed_at, 0.3) << "failsafe entered [s after the kill]";
  EXPECT_LE(w.touchdown_speed, 0.5) << "touchdown speed [m/s]";
  EXPECT_LT(w.worst_speed_error, 0.5) << "|v_z - (-0.3)| from 1 s after entering the failsafe [m/s]";
  EXPECT_LT(w.worst_tilt, 0.3) << "tilt from 0.5 s after entering the failsafe [rad]";
  EXPECT_GT(w.last_odom, w.killed_at + 1.0) << "the simulator kept running after the base station died";
  RecordProperty("touchdown_speed", std::to_string(w.touchdown_speed));
}

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_failsafe_landing");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  return RUN_ALL_TESTS();
}
