// base_station: motion capture -> AttitudeCommand at ~rate (thesis ch. 9), a thin adapter of BaseStation
// (base_station.h: what the vehicle does). Subscribes `mocap/pose`, `gripper/state`, `trajectory` (tracked
// from header.stamp, 0: on receipt; within the tracked one: a splice), `/target/estimate` (the target
// feedback during the grasp); publishes `attitude_cmd`,
// `reference` (TrackingReference) and `gripper/command` (re-armed by a splice).
#include <geometry_msgs/PoseStamped.h>
#include <quad_grasp_msgs/GraspTrajectory.h>
#include <quad_grasp_msgs/GripperCommand.h>
#include <quad_grasp_msgs/GripperState.h>
#include <quad_grasp_msgs/TrackingReference.h>
#include <ros/ros.h>

#include "quad_grasp_planner/lockstep_client.h"
#include "quad_grasp_planner/model_ros_conversions.h"
#include "quad_se3_controller/base_station.h"
#include "quad_se3_controller/ros_conversions.h"

namespace qgp = quad_grasp_planner;
namespace qsc = quad_se3_controller;

int main(int argc, char** argv) {
  ros::init(argc, argv, "base_station");
  ros::NodeHandle nh, pnh("~");
  qgp::VehicleParams vehicle;
  qsc::ControllerGains gains;
  qsc::BaseStationParams params;
  std::string why;
  if (!qgp::loadVehicleParams(nh, &vehicle, &why) || !qsc::loadGains(pnh, &gains, &why) ||
      !qsc::loadBaseStationParams(pnh, &params, &why)) {
    ROS_FATAL("base_station: %s", why.c_str());
    return 1;
  }
  qsc::warnUnknownControllerKeys(pnh, "base_station");
  qsc::BaseStation station(vehicle, gains, params);
  ros::Publisher cmd_pub = nh.advertise<quad_grasp_msgs::AttitudeCommand>("attitude_cmd", 10);
  ros::Publisher ref_pub = nh.advertise<quad_grasp_msgs::TrackingReference>("reference", 10);
  ros::Publisher gripper_pub = nh.advertise<quad_grasp_msgs::GripperCommand>("gripper/command", 10, true);
  // Lockstep (README): the control ticks and the gripper's instant run on the /clock instants the
  // simulator holds for them, and every pose, gripper state and trajectory is reported handled.
  qgp::LockstepClient lockstep(nh);
  const auto simNow = [&] { return lockstep.enabled() ? lockstep.now() : ros::Time::now().toSec(); };
  long gripper_commands = 0, trajectories = 0;

  ros::Subscriber mocap_sub = nh.subscribe<geometry_msgs::PoseStamped>(
      "mocap/pose", 20,
      [&](const geometry_msgs::PoseStamped::ConstPtr& m) {
        const bool first = !station.hold();
        const Eigen::Quaterniond q(m->pose.orientation.w, m->pose.orientation.x, m->pose.orientation.y,
                                   m->pose.orientation.z);
        if (station.mocapReceived(simNow(), m->header.stamp.toSec(), qgp::toEigen(m->pose.position), q) && first) {
          const qgp::FlatOutput& h = *station.hold();
          ROS_INFO("base_station: first mocap pose, holding (%.3f, %.3f, %.3f) yaw %.3f", h.position.x(),
                   h.position.y(), h.position.z(), h.yaw);
        }
        lockstep.consumed("quad/mocap", m->header.stamp.toSec());
        lockstep.report();
      },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  ros::Subscriber gripper_sub = nh.subscribe<quad_grasp_msgs::GripperState>(
      "gripper/state", 10, [&](const quad_grasp_msgs::GripperState::ConstPtr& m) {
        if (station.gripperStateReceived(m->holding)) ROS_INFO("base_station: gripper %s, payload model %.3f kg", m->holding ? "holding" : "released", station.payloadModel());
        lockstep.consumed("quad/gripper/state", m->header.stamp.toSec());
        lockstep.report();
      },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());

  // The target tracker's estimate: the target feedback during the grasp (~target_feedback_lead).
  ros::Subscriber estimate_sub = nh.subscribe<nav_msgs::Odometry>(
      "/target/estimate", 20,
      [&](const nav_msgs::Odometry::ConstPtr& m) {
        const auto& v = m->twist.twist.linear;
        station.targetEstimateReceived(m->header.stamp.toSec(), qgp::toEigen(m->pose.pose.position), Eigen::Vector3d(v.x, v.y, v.z));
        lockstep.consumed("target/estimate", m->header.stamp.toSec());
        lockstep.report();
      },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());

  // The gripper command goes out at the grasp instant (sim time), not at the next control tick.
  const auto gripperAction = [&](double t) {
    const auto action = station.takeGripperAction(t);
    if (!action) return;
    const bool open = *action == qsc::GripperAction::kOpen;
    quad_grasp_msgs::GripperCommand g;
    g.header.stamp = ros::Time(t);
    g.command = open ? quad_grasp_msgs::GripperCommand::OPEN : quad_grasp_msgs::GripperCommand::CLOSE;
    gripper_pub.publish(g);
    lockstep.produced("quad/gripper/command", static_cast<double>(++gripper_commands));
    ROS_INFO("base_station: %s the gripper at t = %.3f s", open ? "opening" : "closing", t - station.trajectoryStart());
  };
  ros::Timer grasp_timer;
  const auto trajectoryReceived = [&](const quad_grasp_msgs::GraspTrajectory& m) {
    const double now = simNow();
    qsc::ReferenceTrajectory candidate;
    std::string problem = qsc::fromMsg(m, &candidate);
    if (problem.empty()) {
      problem = station.trajectoryReceived(now, m.header.stamp.toSec(), candidate, m.grasp_time, m.grasp_duration,
                                           qsc::plannedTarget(m));
    }
    if (!problem.empty()) {
      ROS_ERROR("base_station: refusing trajectory: %s", problem.c_str());
      return;
    }
    ROS_INFO("base_station: %s a %.3f s trajectory (%zu points) from t = %.3f s, grasp at +%.3f s",
             station.splicePending() ? "splice: switching to" : "tracking", m.duration, m.points.size(),
             station.trajectoryStart(), m.grasp_time);
    const std::optional<double> due = station.gripperActionTime();
    if (!due || lockstep.enabled()) return;  // lockstep: the clock callback below takes it at its instant
    grasp_timer = nh.createTimer(
        ros::Duration(std::max(1e-4, *due - now)),
        [&](const ros::TimerEvent& e) { gripperAction(std::max(ros::Time::now(), e.current_expected).toSec()); }, true);
  };
  ros::Subscriber traj_sub = nh.subscribe<quad_grasp_msgs::GraspTrajectory>(
      "trajectory", 1, [&](const quad_grasp_msgs::GraspTrajectory::ConstPtr& m) {
        trajectoryReceived(*m);
        lockstep.consumed("quad/trajectory", static_cast<double>(++trajectories));
        lockstep.report();
      },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());

  bool was_stale = false;
  const auto tick = [&](double now) {
    const std::optional<qsc::BaseStationOutput> out = station.update(now);
    if (station.stale() && !was_stale) {
      // No fresh pose: not commanding, so that the onboard failsafe takes over.
      ROS_WARN("base_station: no motion capture for %.3f s: not commanding", station.mocapAge(now));
    }
    was_stale = station.stale();
    if (!out) return;
    cmd_pub.publish(qsc::commandMsg(*out, now));
    lockstep.produced("quad/attitude_cmd", out->sequence);
    ref_pub.publish(qsc::referenceMsg(*out, now));
  };
  ros::Timer timer;
  if (lockstep.enabled()) {
    lockstep.consumes("quad/mocap", [&] { return mocap_sub.getNumPublishers() > 0; });
    lockstep.consumes("quad/gripper/state", [&] { return gripper_sub.getNumPublishers() > 0; });
    lockstep.consumes("quad/trajectory", [&] { return traj_sub.getNumPublishers() > 0; });
    lockstep.consumes("target/estimate", [&] { return estimate_sub.getNumPublishers() > 0; });
    lockstep.produces("quad/attitude_cmd");
    lockstep.produces("quad/gripper/command");
    lockstep.onClock([&](double now) {
      if (station.controlTickDue(now)) tick(now);
      if (station.gripperActionDue(now)) gripperAction(now);
      return station.nextInstant();
    });
  } else {
    timer = nh.createTimer(ros::Duration(1.0 / params.rate), [&](const ros::TimerEvent&) { tick(ros::Time::now().toSec()); });
  }
  ROS_INFO("base_station: %.0f Hz%s, state and reference predicted %.1f ms ahead of now, waiting for motion capture",
           params.rate, lockstep.enabled() ? " in lockstep" : "", 1e3 * params.reference_lead);
  ros::spin();
  return 0;
}
