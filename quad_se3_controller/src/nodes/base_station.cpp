// base_station: motion capture -> AttitudeCommand at ~rate (thesis ch. 9), a thin adapter of BaseStation
// (base_station.h: what the vehicle does). Subscribes `mocap/pose`, `gripper/state`, `trajectory` (tracked
// from header.stamp, 0: on receipt; within the tracked one: a splice), `/target/estimate` (the target
// feedback during the grasp); publishes `attitude_cmd`, `reference` and `gripper/command` (re-armed by a splice).
#include <quad_grasp_msgs/GripperState.h>
#include <ros/ros.h>

#include "quad_grasp_planner/nodes/lockstep_client.h"
#include "quad_grasp_planner/nodes/node_context.h"
#include "quad_grasp_planner/nodes/publish_shared.h"
#include "quad_grasp_planner/model_ros_conversions.h"
#include "quad_se3_controller/base_station.h"
#include "quad_se3_controller/ros_conversions.h"

namespace qgp = quad_grasp_planner;

namespace quad_se3_controller {

int runBaseStation(quad_grasp_planner::NodeContext& ctx) {
  ros::NodeHandle &nh = ctx.nh, &pnh = ctx.pnh;
  qgp::VehicleParams vehicle;
  ControllerGains gains;
  BaseStationParams params;
  std::string why;
  if (!qgp::loadVehicleParams(nh, &vehicle, &why) || !loadGains(pnh, &gains, &why) ||
      !loadBaseStationParams(pnh, &params, &why)) {
    ROS_FATAL("base_station: %s", why.c_str());
    return 1;
  }
  warnUnknownControllerKeys(pnh, "base_station");
  BaseStation station(vehicle, gains, params);
  ros::Publisher cmd_pub = nh.advertise<quad_grasp_msgs::AttitudeCommand>("attitude_cmd", 10);
  ros::Publisher ref_pub = nh.advertise<quad_grasp_msgs::TrackingReference>("reference", 10);
  ros::Publisher gripper_pub = nh.advertise<quad_grasp_msgs::GripperCommand>("gripper/command", 10, true);
  // Lockstep (README): ticks and the gripper's instant on the instants held for them; every input reported handled.
  qgp::LockstepClient lockstep(nh, ctx.name);
  const auto simNow = [&] { return lockstep.enabled() ? lockstep.now() : ros::Time::now().toSec(); };
  long gripper_commands = 0, trajectories = 0;
  const ros::TransportHints fast = ros::TransportHints().tcpNoDelay();
  ros::Subscriber mocap_sub = nh.subscribe<geometry_msgs::PoseStamped>(
      "mocap/pose", 20, [&](const geometry_msgs::PoseStamped::ConstPtr& m) {
        const bool first = !station.hold();
        if (mocapReceived(&station, simNow(), *m) && first) {
          const Eigen::Vector3d& h = station.hold()->position;
          ROS_INFO("base_station: first mocap pose, holding (%.3f, %.3f, %.3f) yaw %.3f", h.x(), h.y(), h.z(), station.hold()->yaw);
        }
        lockstep.handled("quad/mocap", m->header.stamp.toSec());
      }, ros::VoidConstPtr(), fast);
  ros::Subscriber gripper_sub = nh.subscribe<quad_grasp_msgs::GripperState>(
      "gripper/state", 10, [&](const quad_grasp_msgs::GripperState::ConstPtr& m) {
        if (station.gripperStateReceived(m->holding, m->header.stamp.toSec())) {
          ROS_INFO("base_station: gripper %s, payload model %.3f kg", m->holding ? "holding" : "released", station.payloadModel());
        }
        lockstep.handled("quad/gripper/state", m->header.stamp.toSec());
      }, ros::VoidConstPtr(), fast);
  // The target tracker's estimate: the target feedback during the grasp (~target_feedback_lead).
  ros::Subscriber estimate_sub = nh.subscribe<nav_msgs::Odometry>(
      "/target/estimate", 20, [&](const nav_msgs::Odometry::ConstPtr& m) {
        targetEstimateReceived(&station, *m);
        lockstep.handled("target/estimate", m->header.stamp.toSec());
      }, ros::VoidConstPtr(), fast);
  // The gripper command goes out at the grasp instant (sim time), not at the next control tick.
  const auto gripperAction = [&](double t) {
    if (const auto action = station.takeGripperAction(t)) {
      gripper_pub.publish(gripperCommandMsg(*action, t));
      lockstep.produced("quad/gripper/command", static_cast<double>(++gripper_commands));
      ROS_INFO("base_station: %s the gripper at t = %.3f s, payload model %.3f kg",
               *action == GripperAction::kOpen ? "opening" : "closing", t - station.trajectoryStart(), station.payloadModel());
    }
  };
  ros::Timer grasp_timer, timer;  // real time: the gripper's instant, the control ticks
  ros::Subscriber traj_sub = nh.subscribe<quad_grasp_msgs::GraspTrajectory>(
      "trajectory", 1, [&](const quad_grasp_msgs::GraspTrajectory::ConstPtr& m) {
        const double now = simNow();
        const std::string problem = trajectoryReceived(&station, now, *m);
        lockstep.handled("quad/trajectory", static_cast<double>(++trajectories));
        if (!problem.empty()) {
          ROS_ERROR("base_station: refusing trajectory: %s", problem.c_str());
          return;
        }
        ROS_INFO("base_station: %s a %.3f s trajectory (%zu points) from t = %.3f s, grasp at +%.3f s",
                 station.splicePending() ? "splice: switching to" : "tracking", m->duration, m->points.size(),
                 station.trajectoryStart(), m->grasp_time);
        const std::optional<double> due = station.gripperActionTime();
        if (!due || lockstep.enabled()) return;  // lockstep: the clock callback below takes it at its instant
        grasp_timer = nh.createTimer(ros::Duration(std::max(1e-4, *due - now)), [&](const ros::TimerEvent& e) {
          gripperAction(std::max(ros::Time::now(), e.current_expected).toSec());
        }, true);
      }, ros::VoidConstPtr(), fast);

  const auto tick = [&](double now) {
    const std::optional<BaseStationOutput> out = station.update(now);
    // No fresh pose: not commanding, so that the onboard failsafe takes over.
    if (station.wentStale()) ROS_WARN("base_station: no motion capture for %.3f s: not commanding", station.mocapAge(now));
    if (!out) return;
    qgp::publishShared(cmd_pub, commandMsg(*out, now));
    lockstep.produced("quad/attitude_cmd", out->sequence);
    qgp::publishShared(ref_pub, referenceMsg(*out, now));
  };
  if (lockstep.enabled()) {
    lockstep.consumes("quad/mocap", [&] { return mocap_sub.getNumPublishers() > 0; });
    lockstep.consumes("quad/gripper/state", [&] { return gripper_sub.getNumPublishers() > 0; });
    lockstep.consumes("quad/trajectory", [&] { return traj_sub.getNumPublishers() > 0; });
    lockstep.consumes("target/estimate", [&] { return estimate_sub.getNumPublishers() > 0; });
    for (const char* stream : {"quad/attitude_cmd", "quad/gripper/command"}) lockstep.produces(stream);
    lockstep.onClock([&](double now) {
      if (station.controlTickDue(now)) tick(now);
      if (station.gripperActionDue(now)) gripperAction(now);
      return station.nextInstant();
    });
  } else {
    timer = nh.createTimer(ros::Duration(1.0 / params.rate), [&](const ros::TimerEvent&) { tick(ros::Time::now().toSec()); });
  }
  ROS_INFO("base_station: %.0f Hz%s, predicting %.1f ms ahead, waiting for motion capture", params.rate,
           lockstep.enabled() ? " in lockstep" : "", 1e3 * params.reference_lead);
  ctx.spin();
  return 0;
}

}  // namespace quad_se3_controller
