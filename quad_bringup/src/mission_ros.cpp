#include "quad_bringup/mission_ros.h"

#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/Vector3Stamped.h>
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

#include <quad_grasp_msgs/SetTarget.h>

#include "quad_bringup/rviz_markers.h"
#include "quad_grasp_planner/ros_conversions.h"

namespace quad_bringup {

namespace qgm = quad_grasp_msgs;

void recordMission(ros::NodeHandle& nh, BagRecorder* bag, Mission* mission, Replanner* replanner,
                   std::atomic<bool>* controller_ready, quad_grasp_planner::LockstepClient* lockstep) {
  bag->record<nav_msgs::Odometry>(nh, "/quad/ground_truth/odom", [mission](const nav_msgs::Odometry& m) {
    const auto& o = m.pose.pose.orientation;
    mission->groundTruth(m.header.stamp.toSec(), quad_grasp_planner::toEigen(m.pose.pose.position),
                         Eigen::Quaterniond(o.w, o.x, o.y, o.z));
  });
  bag->record<qgm::GripperState>(nh, "/quad/gripper/state",
                                 [mission](const qgm::GripperState& m) { mission->gripperState(m.holding); });
  bag->record<qgm::TrackingReference>(nh, "/quad/reference", [controller_ready, mission](const qgm::TrackingReference& m) {
    *controller_ready = true;
    mission->referenceShift(m.header.stamp.toSec(), quad_grasp_planner::toEigen(m.target_correction));
  });
  bag->record<qgm::RotorCommand>(nh, "/quad/rotor_cmd", [mission](const qgm::RotorCommand& m) {
    mission->rotorCommand(m.header.stamp.toSec(), Eigen::Vector4d(m.forces[0], m.forces[1], m.forces[2], m.forces[3]));
  });
  bag->record<nav_msgs::Odometry>(nh, "/target/odom", [mission](const nav_msgs::Odometry& m) {
    mission->targetTruth(m.header.stamp.toSec(), quad_grasp_planner::toEigen(m.pose.pose.position));
  });
  const ros::Subscriber estimates = bag->record<nav_msgs::Odometry>(nh, "/target/estimate", [replanner, lockstep](const nav_msgs::Odometry& m) {
    const TargetObservation e = observationFromMsg(m);
    const std::string rejected = replanner->estimateReceived(e);
    if (!rejected.empty()) ROS_WARN_THROTTLE(1.0, "mission: rejected %s", rejected.c_str());
    lockstep->handled("target/estimate", e.stamp);
  });
  lockstep->consumes("target/estimate", [estimates] { return estimates.getNumPublishers() > 0; });
  bag->record<geometry_msgs::PoseStamped>(nh, "/target/mocap/pose");
  bag->record<geometry_msgs::PoseStamped>(nh, "/quad/mocap/pose");
  bag->record<sensor_msgs::Imu>(nh, "/quad/imu");
  for (const char* topic : {"/quad/attitude_cmd", "/quad/onboard/attitude_cmd"}) bag->record<qgm::AttitudeCommand>(nh, topic);
  bag->record<qgm::GripperCommand>(nh, "/quad/gripper/command");
  bag->record<qgm::OnboardStatus>(nh, "/quad/onboard/status");
  bag->record<geometry_msgs::Vector3Stamped>(nh, "/quad/sim/touchdown");
  bag->record<qgm::GraspTrajectory>(nh, "/quad/trajectory");
  for (const char* topic : {"/tf", "/tf_static"}) bag->record<tf2_msgs::TFMessage>(nh, topic);
}

bool waitFor(const std::function<bool()>& condition, double wall_timeout, const char* what,
             quad_grasp_planner::LockstepClient* lockstep) {
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(wall_timeout);
  const bool held = lockstep && lockstep->enabled();
  while (ros::ok() && !condition()) {
    if (ros::WallTime::now() > give_up) {
      ROS_ERROR("mission: gave up waiting for %s after %.0f s", what, wall_timeout);
      return false;
    }
    if (held) {
      lockstep->waitUntil(lockstep->now() + 0.005);
    } else {
      ros::WallDuration(0.01).sleep();
    }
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

namespace quad_bringup {

namespace qgp = quad_grasp_planner;

RosMissionWorld::RosMissionWorld(ros::NodeHandle& nh, BagRecorder& bag, MissionViews& views,
                                 const MissionNodeParams& config, quad_grasp_planner::LockstepClient& lockstep)
    : bag_(bag),
      views_(views),
      config_(config),
      planner_(nh.serviceClient<qgm::PlanGrasp>("/plan_grasp")),
      set_target_(nh.serviceClient<qgm::SetTarget>("/quad/sim/set_target")),
      trajectory_(nh.advertise<qgm::GraspTrajectory>("/quad/trajectory", 1, true)),
      lockstep_(lockstep) {
  lockstep_.produces("quad/trajectory");
}

double RosMissionWorld::now() const { return lockstep_.enabled() ? lockstep_.now() : ros::Time::now().toSec(); }

bool RosMissionWorld::waitUntil(double t, const char* what) {
  if (lockstep_.enabled()) {
    // An instant already reached: keep holding the one held now (the end of the previous grasp, say), so
    // that the plan made next is made at it. Releasing it would let the simulator run on while the
    // planner works: its trajectory would start late.
    if (t <= now() + 1e-9) return ros::ok();
    return lockstep_.waitUntil(t);
  }
  return quad_bringup::waitFor([&] { return ros::Time::now().toSec() >= t; }, config_.wait_timeout + t, what);
}

bool RosMissionWorld::advance(double t) {
  if (lockstep_.enabled()) return lockstep_.waitUntil(t) && ros::ok();
  ros::WallDuration(0.002).sleep();
  return ros::ok();
}

bool RosMissionWorld::waitFor(const std::function<bool()>& condition, const char* what) {
  return quad_bringup::waitFor(condition, config_.wait_timeout, what, &lockstep_);
}

bool RosMissionWorld::waitForServices(double timeout) {
  return quad_bringup::waitFor([&] { return planner_.exists() && set_target_.exists(); }, timeout,
                               "/plan_grasp and /quad/sim/set_target");
}

std::string RosMissionWorld::plan(const qgp::PlanRequest& request, FlownPlan* flown) {
  qgm::PlanGrasp srv;
  srv.request = toMsg(request);
  if (!planner_.call(srv)) return "service call failed";
  flown->answer = answers_.add(srv.response);
  flown->planning_time = srv.response.planning_time;
  if (!srv.response.success) return srv.response.message;
  return fromMsg(srv.response, flown);
}

void RosMissionWorld::placeTarget(double stamp, const Eigen::Vector3d& position, const Eigen::Vector3d& velocity) {
  qgm::SetTarget st;
  st.request.stamp = ros::Time(stamp);
  st.request.position = qgp::toPointMsg(position);
  st.request.velocity = qgp::toVector3Msg(velocity);
  if (!set_target_.call(st) || !st.response.success) ROS_WARN("mission: could not place the target");
}

void RosMissionWorld::send(const FlownPlan& plan, double start, bool splice, size_t grasp) {
  const qgm::PlanGrasp::Response* answer = answers_.find(plan.answer);
  if (!answer) {
    ROS_ERROR("mission: no answer numbered %d to send (the last two are kept)", plan.answer);
    return;
  }
  if (!splice) {
    bag_.writeLatched("/mission/plan", ros::Time(now()), *answer);
    views_.addPlan(*answer, grasp);
  }
  qgm::GraspTrajectory traj = answer->trajectory;
  traj.header.stamp = ros::Time(start);
  trajectory_.publish(traj);
  lockstep_.produced("quad/trajectory", static_cast<double>(++trajectories_));
  if (splice) {
    bag_.writeLatched("/mission/replan", ros::Time(now()), *answer);
    ROS_DEBUG("mission: re-plan spliced at t = %.3f s, grasp at t = %.3f s", start, start + answer->trajectory.grasp_time);
  }
}

void RosMissionWorld::warn(const std::string& message) { ROS_WARN("%s", message.c_str()); }

}  // namespace quad_bringup
