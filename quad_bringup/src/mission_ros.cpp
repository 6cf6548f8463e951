#include "quad_bringup/mission_ros.h"

#include <geometry_msgs/PoseStamped.h>
#include <nav_msgs/Odometry.h>
#include <nav_msgs/Path.h>
#include <quad_grasp_msgs/AttitudeCommand.h>
#include <quad_grasp_msgs/GripperCommand.h>
#include <quad_grasp_msgs/GripperState.h>
#include <quad_grasp_msgs/OnboardStatus.h>
#include <quad_grasp_msgs/RotorCommand.h>
#include <quad_grasp_msgs/TrackingReference.h>
#include <sensor_msgs/Imu.h>
#include <tf2_msgs/TFMessage.h>

#include "quad_bringup/rviz_markers.h"
#include "quad_grasp_planner/ros_conversions.h"

namespace quad_bringup {

namespace qgm = quad_grasp_msgs;

void recordMission(ros::NodeHandle& nh, BagRecorder* bag, Mission* mission, std::atomic<bool>* controller_ready) {
  bag->record<nav_msgs::Odometry>(nh, "/quad/ground_truth/odom", [mission](const nav_msgs::Odometry& m) {
    const auto& o = m.pose.pose.orientation;
    mission->groundTruth(m.header.stamp.toSec(), quad_grasp_planner::toEigen(m.pose.pose.position),
                         Eigen::Quaterniond(o.w, o.x, o.y, o.z));
  });
  bag->record<qgm::GripperState>(nh, "/quad/gripper/state",
                                 [mission](const qgm::GripperState& m) { mission->gripperState(m.holding); });
  bag->record<qgm::TrackingReference>(nh, "/quad/reference",
                                      [controller_ready](const qgm::TrackingReference&) { *controller_ready = true; });
  bag->record<qgm::RotorCommand>(nh, "/quad/rotor_cmd", [mission](const qgm::RotorCommand& m) {
    mission->rotorCommand(m.header.stamp.toSec(), Eigen::Vector4d(m.forces[0], m.forces[1], m.forces[2], m.forces[3]));
  });
  bag->record<nav_msgs::Odometry>(nh, "/target/odom");
  bag->record<geometry_msgs::PoseStamped>(nh, "/quad/mocap/pose");
  bag->record<sensor_msgs::Imu>(nh, "/quad/imu");
  for (const char* topic : {"/quad/attitude_cmd", "/quad/onboard/attitude_cmd"}) bag->record<qgm::AttitudeCommand>(nh, topic);
  bag->record<qgm::GripperCommand>(nh, "/quad/gripper/command");
  bag->record<qgm::OnboardStatus>(nh, "/quad/onboard/status");
  bag->record<qgm::GraspTrajectory>(nh, "/quad/trajectory");
  for (const char* topic : {"/tf", "/tf_static"}) bag->record<tf2_msgs::TFMessage>(nh, topic);
}

bool waitFor(const std::function<bool()>& condition, double wall_timeout, const char* what) {
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(wall_timeout);
  while (ros::ok() && !condition()) {
    if (ros::WallTime::now() > give_up) {
      ROS_ERROR("mission: gave up waiting for %s after %.0f s", what, wall_timeout);
      return false;
    }
    ros::WallDuration(0.01).sleep();
  }
  return ros::ok();
}

MissionViews::MissionViews(ros::NodeHandle& nh, BagRecorder& bag, const quad_grasp_planner::VehicleParams& vehicle)
    : bag_(bag),
      gripper_radius_(vehicle.gripper_radius),
      markers_(vehicleMarkers(vehicle, "quad/base_link", "target")),
      markers_pub_(nh.advertise<visualization_msgs::MarkerArray>("/mission/markers", 10, true)),
      flown_pub_(nh.advertise<nav_msgs::Path>("/mission/flown_path", 1, true)),
      flown_gripper_pub_(nh.advertise<nav_msgs::Path>("/mission/flown_gripper_path", 1, true)) {}

void MissionViews::publishMarkers() {
  markers_pub_.publish(markers_);
  bag_.writeLatched("/mission/markers", ros::Time::now(), markers_);
}

void MissionViews::addPlan(const quad_grasp_msgs::PlanGrasp::Response& plan, size_t index) {
  const visualization_msgs::MarkerArray more = planMarkers(plan, static_cast<int>(index), gripper_radius_);
  markers_.markers.insert(markers_.markers.end(), more.markers.begin(), more.markers.end());
  publishMarkers();
}

void MissionViews::publishFlown(const Mission& mission) {
  std::vector<TimedPoint> body, gripper;
  mission.flownPaths(&body, &gripper);
  if (body.empty()) return;
  // Ground truth at 20 Hz.
  const nav_msgs::Path flown = pathMsg(body, 0.05, "world"), flown_gripper = pathMsg(gripper, 0.05, "world");
  flown_pub_.publish(flown);
  flown_gripper_pub_.publish(flown_gripper);
  bag_.writeLatched("/mission/flown_path", ros::Time::now(), flown);
  bag_.writeLatched("/mission/flown_gripper_path", ros::Time::now(), flown_gripper);
}

}  // namespace quad_bringup
