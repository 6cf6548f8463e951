// target_tracker: the target as the base station knows it (a thin adapter of TargetEstimator,
// target_estimator.h). Subscribes `/target/mocap/pose` (PoseStamped, capture-instant stamps); publishes
// `/target/estimate` (nav_msgs/Odometry with covariance) for every accepted pose. Rejected poses
// (non-finite, a jump beyond ~target_estimator/max_innovation) are logged with their reason; a target
// not seen for ~target_estimator/timeout is reported lost, and found again with a new track.
// Parameters: ~target_estimator/* (controller.yaml), ~world_frame, ~target_frame.
#include <geometry_msgs/PoseStamped.h>
#include <ros/ros.h>

#include "quad_grasp_planner/nodes/lockstep_client.h"
#include "quad_grasp_planner/nodes/node_context.h"
#include "quad_grasp_planner/nodes/publish_shared.h"
#include "quad_grasp_planner/model_ros_conversions.h"
#include "quad_se3_controller/ros_conversions.h"

namespace qsc = quad_se3_controller;

namespace quad_se3_controller {

int runTargetTracker(quad_grasp_planner::NodeContext& ctx) {
  ros::NodeHandle &nh = ctx.nh, &pnh = ctx.pnh;
  qsc::TargetEstimatorParams params;
  std::string why, world_frame = "world", target_frame = "target_estimate";
  if (!qsc::loadTargetEstimatorParams(pnh, &params, &why)) {
    ROS_FATAL("target_tracker: %s", why.c_str());
    return 1;
  }
  pnh.param("world_frame", world_frame, world_frame);
  pnh.param("target_frame", target_frame, target_frame);
  qsc::warnUnknownControllerKeys(pnh, "target_tracker");
  qsc::TargetEstimator estimator(params);
  ros::Publisher pub = nh.advertise<nav_msgs::Odometry>("/target/estimate", 20);
  long track = 0;
  quad_grasp_planner::LockstepClient lockstep(nh, ctx.name);  // lockstep: every pose reported handled, every estimate produced
  const auto handle = [&](const geometry_msgs::PoseStamped& m) {
    const std::string rejected = estimator.update(m.header.stamp.toSec(), quad_grasp_planner::toEigen(m.pose.position));
    if (!rejected.empty()) {
      ROS_WARN_THROTTLE(1.0, "target_tracker: rejected %s (%ld rejected so far)", rejected.c_str(), estimator.rejected());
      return;
    }
    const qsc::TargetEstimate& e = estimator.estimate();
    if (e.track != track) {
      ROS_INFO("target_tracker: track %ld starts at (%.3f, %.3f, %.3f), t = %.3f s", e.track, e.position.x(),
               e.position.y(), e.position.z(), e.stamp);
      track = e.track;
    }
    quad_grasp_planner::publishShared(pub, qsc::toOdometryMsg(e, world_frame, target_frame));
    lockstep.produced("target/estimate", e.stamp);
  };
  ros::Subscriber sub = nh.subscribe<geometry_msgs::PoseStamped>(
      "/target/mocap/pose", 20,
      [&](const geometry_msgs::PoseStamped::ConstPtr& m) {
        handle(*m);
        lockstep.handled("target/mocap", m->header.stamp.toSec());
      },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  lockstep.consumes("target/mocap", [&] { return sub.getNumPublishers() > 0; });
  lockstep.produces("target/estimate");
  bool lost = false;
  ros::Timer watch = nh.createTimer(ros::Duration(0.05), [&](const ros::TimerEvent&) {
    const double now = ros::Time::now().toSec();
    if (!estimator.initialised()) return;
    const bool fresh = estimator.fresh(now);
    if (!fresh && !lost) {
      ROS_WARN("target_tracker: target not seen for %.3f s (timeout %.3f s): its estimate is stale",
               now - estimator.estimate().stamp, params.timeout);
    }
    lost = !fresh;
  });
  ROS_INFO("target_tracker: constant-velocity filter, position noise %.1f mm, acceleration noise %.2f m^2/s^3, gate %.2f m",
           1e3 * params.position_noise, params.acceleration_noise, params.max_innovation);
  ctx.spin();
  return 0;
}

}  // namespace quad_se3_controller
