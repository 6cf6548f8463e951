// rostest: kill the base station (SIGKILL, as a crash would) while the vehicle flies the default
// maneuver, at the instant ~kill_at names on the first plan received: `fastest_descent` (the approach's
// fastest downward speed) or `closure` (the middle of the closure, the gripper at the target's height);
// or ~kill_after seconds into the maneuver. The vehicle side keeps running, the onboard failsafe lands it:
// within 1 s of entering the failsafe the vertical speed is within 0.5 m/s of the 0.3 m/s descent, the
// tilt stays below 0.3 rad, it touches down (body or gripper) at <= 0.5 m/s, having braked its horizontal
// speed below 0.5 m/s, and stays landed (OnboardStatus.landed, the body's height unchanged). Judged from the bag the
// mission records (~bag: the onboard status, ground truth and the simulator's touchdown report), read once
// the mission has ended and closed it.
#include <XmlRpcClient.h>
#include <geometry_msgs/Vector3Stamped.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <quad_grasp_msgs/GraspTrajectory.h>
#include <quad_grasp_msgs/OnboardStatus.h>
#include <ros/master.h>
#include <ros/package.h>
#include <ros/network.h>
#include <ros/ros.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <signal.h>
#include <sys/wait.h>

#include <Eigen/Geometry>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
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

// What the bag says about the landing after the kill at sim time `killed_at`.
struct Landing {
  double failsafe_since = -1.0;   // sim time the onboard loop entered its failsafe
  double worst_speed_error = 0.0; // |v_z + 0.3| from 1 s after that, until touchdown [m/s]
  double worst_tilt = 0.0;        // from 0.5 s after that, until touchdown [rad]
  double touchdown_speed = -1.0;  // first touchdown after the kill [m/s]
  double touchdown_at = -1.0;     // [s]
  double last_odom = 0.0;         // last ground-truth sample [s]
  size_t odom_samples = 0;        // between the failsafe and the touchdown
  // From 0.5 s after the touchdown to the end of the bag: how far the body's height moved (it rests, or it
  // lifts off again), and for how long it was watched [m], [s]
  double rest_height_min = 1e9, rest_height_max = -1e9, rest_watched = 0.0;
  double landed_at = -1.0;        // the onboard status first reports landed [s]
  double horizontal_speed = -1.0; // at the last sample before the touchdown [m/s]
  double drift = 0.0;             // horizontal distance from the failsafe's entry to the touchdown [m]
  Eigen::Vector2d entered_at = Eigen::Vector2d::Constant(NAN);
  bool took_off_again = false;    // a status after that no longer does
};

Landing landingFromBag(const std::string& path, double killed_at) {
  Landing l;
  rosbag::Bag bag(path, rosbag::bagmode::Read);
  // First the instants: the failsafe's entry and the touchdown; then the flight between them.
  for (const rosbag::MessageInstance& m : rosbag::View(bag, rosbag::TopicQuery(std::vector<std::string>{"/quad/onboard/status", "/quad/sim/touchdown"}))) {
    if (const auto s = m.instantiate<quad_grasp_msgs::OnboardStatus>()) {
      const double t = s->header.stamp.toSec();
      if (s->mode == quad_grasp_msgs::OnboardStatus::MODE_FAILSAFE && t > killed_at && l.failsafe_since < 0.0) l.failsafe_since = t;
      if (s->landed && l.landed_at < 0.0) l.landed_at = t;
      if (!s->landed && l.landed_at >= 0.0) l.took_off_again = true;
    } else if (const auto d = m.instantiate<geometry_msgs::Vector3Stamped>()) {
      const double t = d->header.stamp.toSec();
      if (t > killed_at && l.touchdown_speed < 0.0) {
        l.touchdown_speed = -d->vector.z;
        l.touchdown_at = t;
      }
    }
  }
  for (const rosbag::MessageInstance& m : rosbag::View(bag, rosbag::TopicQuery(std::string("/quad/ground_truth/odom")))) {
    const auto o = m.instantiate<nav_msgs::Odometry>();
    if (!o) continue;
    const double t = o->header.stamp.toSec();
    l.last_odom = std::max(l.last_odom, t);
    if (l.touchdown_at >= 0.0 && t >= l.touchdown_at + 0.5) {
      l.rest_height_min = std::min(l.rest_height_min, o->pose.pose.position.z);
      l.rest_height_max = std::max(l.rest_height_max, o->pose.pose.position.z);
      l.rest_watched = t - (l.touchdown_at + 0.5);
    }
    if (l.failsafe_since < 0.0 || t < l.failsafe_since || (l.touchdown_at >= 0.0 && t >= l.touchdown_at)) continue;
    ++l.odom_samples;
    const Eigen::Quaterniond q(o->pose.pose.orientation.w, o->pose.pose.orientation.x, o->pose.pose.orientation.y,
                               o->pose.pose.orientation.z);
    const Eigen::Vector3d v_W = q * Eigen::Vector3d(o->twist.twist.linear.x, o->twist.twist.linear.y, o->twist.twist.linear.z);
    const double tilt = std::acos(std::clamp((q * Eigen::Vector3d::UnitZ()).z(), -1.0, 1.0));
    if (t > l.failsafe_since + 0.5) l.worst_tilt = std::max(l.worst_tilt, tilt);
    const Eigen::Vector2d p(o->pose.pose.position.x, o->pose.pose.position.y);
    if (!l.entered_at.allFinite()) l.entered_at = p;
    l.drift = (p - l.entered_at).norm();
    l.horizontal_speed = v_W.head<2>().norm();
    if (t > l.failsafe_since + 1.0) l.worst_speed_error = std::max(l.worst_speed_error, std::abs(v_W.z() + 0.3));
  }
  return l;
}

TEST(FailsafeLanding, KillingTheBaseStationMidManeuverLandsTheVehicleSoftly) {
  ros::NodeHandle nh, pnh("~");
  double kill_after = -1.0;
  std::string kill_at;
  pnh.param("kill_after", kill_after, kill_after);
  pnh.param("kill_at", kill_at, kill_at);
  ASSERT_TRUE(kill_at == "fastest_descent" || kill_at == "closure" || (kill_at.empty() && kill_after >= 0.0))
      << "~kill_at must be fastest_descent or closure, or ~kill_after >= 0 [s]";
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
  ASSERT_TRUE(waitUntil([&] { return kill_time >= 0.0; }, 120.0)) << "no trajectory from the mission";
  ASSERT_TRUE(waitUntil([&] { return ros::Time::now().toSec() >= kill_time; }, 60.0));
  RecordProperty("kill_time", std::to_string(kill_time));
  RecordProperty("planned_vertical_speed_at_kill", std::to_string(descent));
  if (kill_at == "fastest_descent") {
    EXPECT_LT(descent, -1.0) << "the kill falls where the plan descends fast [m/s]";
  }
  const int pid = nodePid("/quad/base_station");
  ASSERT_GT(pid, 0) << "no pid for /quad/base_station";
  const double killed_at = ros::Time::now().toSec();
  ASSERT_EQ(kill(pid, SIGKILL), 0);
  // The mission records until its grasp's measurement (the launch gives it a settle time past the
  // touchdown), then closes the bag and exits.
  ASSERT_TRUE(waitUntil([] { return nodePid("/mission") < 0; }, 150.0)) << "the mission did not end";
  std::string bag;
  ASSERT_TRUE(pnh.getParam("bag", bag)) << "~bag: the mission's bag";
  const Landing w = landingFromBag(bag, killed_at);
  ASSERT_GT(w.failsafe_since, 0.0) << "the onboard loop never entered its failsafe (bag " << bag << ")";
  ASSERT_GE(w.touchdown_speed, 0.0) << "no touchdown after the kill in the bag " << bag;
  EXPECT_LT(w.failsafe_since - killed_at, 0.3) << "failsafe entered [s after the kill]";
  EXPECT_LE(w.touchdown_speed, 0.5) << "touchdown speed [m/s]";
  EXPECT_GT(w.odom_samples, 100u) << "ground truth between the failsafe and the touchdown (200 Hz)";
  EXPECT_LT(w.worst_speed_error, 0.5) << "|v_z - (-0.3)| from 1 s after entering the failsafe [m/s]";
  EXPECT_LT(w.worst_tilt, 0.3) << "tilt from 0.5 s after entering the failsafe [rad]";
  // It brakes the horizontal velocity the link died at rather than coasting on at it: 2.6 m/s at the fastest
  // descent, down to 0.32 m/s at the touchdown 1.9 s later; mid-closure 1.7 m/s (3 m/s while levelling),
  // 0.10 m/s 4.8 s later.
  EXPECT_LT(w.horizontal_speed, 0.5) << "horizontal speed at the touchdown [m/s]";
  EXPECT_GT(w.last_odom, w.touchdown_at) << "the simulator kept running after the base station died";
  // Landed, it stays landed: the onboard loop puts its rotors at their minimum (a loop that kept flying a
  // drifting estimate lifted the vehicle off again seconds later).
  EXPECT_GT(w.rest_watched, 5.0) << "the bag watches the vehicle after the touchdown [s]";
  EXPECT_GT(w.landed_at, w.touchdown_at) << "the onboard status reports landed after the touchdown";
  EXPECT_LT(w.landed_at, w.touchdown_at + 1.0) << "within failsafe_landed_time (0.5 s) and a status period [s]";
  EXPECT_FALSE(w.took_off_again) << "a status after the first landed one no longer reports it";
  EXPECT_LT(w.rest_height_max - w.rest_height_min, 0.01) << "the body's height after the touchdown moved [m]";
  RecordProperty("touchdown_speed", std::to_string(w.touchdown_speed));
  RecordProperty("touchdown_after_kill", std::to_string(w.touchdown_at - killed_at));
  RecordProperty("worst_tilt_after_half_a_second", std::to_string(w.worst_tilt));
  RecordProperty("worst_vertical_speed_error_after_a_second", std::to_string(w.worst_speed_error));
  RecordProperty("resting_height_span", std::to_string(w.rest_height_max - w.rest_height_min));
  RecordProperty("resting_watched", std::to_string(w.rest_watched));
  RecordProperty("landed_after_touchdown", std::to_string(w.landed_at - w.touchdown_at));
  RecordProperty("horizontal_speed_at_touchdown", std::to_string(w.horizontal_speed));
  // inspect_grasp tells the same landing from the same bag (one implementation of the figures in effect).
  const std::string report = bag + ".inspect.txt";
  const std::string command = "/usr/bin/python3 " + ros::package::getPath("quad_bringup") + "/scripts/inspect_grasp " +
                              bag + " > " + report + " 2>&1";
  const int status = std::system(command.c_str());
  std::ifstream in(report);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_TRUE(WIFEXITED(status) && (WEXITSTATUS(status) == 0 || WEXITSTATUS(status) == 3)) << text;
  const size_t line = text.find("failsafe: entered at t = ");
  ASSERT_NE(line, std::string::npos) << "inspect_grasp reports the failsafe:\n" << text;
  double entered = 0.0, moving = 0.0, after = 0.0, down = -1.0, sideways = -1.0;
  ASSERT_EQ(std::sscanf(text.c_str() + line, "failsafe: entered at t = %lf s moving at %lf m/s; touchdown %lf s later at %lf m/s, %lf m/s sideways",
                        &entered, &moving, &after, &down, &sideways), 5)
      << text.substr(line);
  EXPECT_NEAR(entered, w.failsafe_since, 1e-3) << text.substr(line);
  EXPECT_NEAR(down, w.touchdown_speed, 0.006) << text.substr(line);
  EXPECT_NEAR(sideways, w.horizontal_speed, 0.006) << text.substr(line);
  EXPECT_NE(text.find("reported landed at t = ", line), std::string::npos) << text.substr(line);
  RecordProperty("drift_to_touchdown", std::to_string(w.drift));
}

}  // namespace

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_failsafe_landing");
  ros::AsyncSpinner spinner(2);
  spinner.start();
  return RUN_ALL_TESTS();
}
