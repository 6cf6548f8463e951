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
  bag->record<qgm::TrackingReference>(nh, "/quad/reference",
                                      [controller_ready](const qgm::TrackingReference&) { *controller_ready = true; });
  bag->record<qgm::RotorCommand>(nh, "/quad/rotor_cmd", [mission](const qgm::RotorCommand& m) {
    mission->rotorCommand(m.header.stamp.toSec(), Eigen::Vector4d(m.forces[0], m.forces[1], m.forces[2], m.forces[3]));
  });
  bag->record<nav_msgs::Odometry>(nh, "/target/odom", [mission](const nav_msgs::Odometry& m) {
    mission->targetTruth(m.header.stamp.toSec(), quad_grasp_planner::toEigen(m.pose.pose.position));
  });
  const ros::Subscriber estimates = bag->record<nav_msgs::Odometry>(nh, "/target/estimate", [replanner, lockstep](const nav_msgs::Odometry& m) {
    const auto& v = m.twist.twist.linear;
    TargetObservation e;
    e.stamp = m.header.stamp.toSec();
    e.position = quad_grasp_planner::toEigen(m.pose.pose.position);
    e.velocity = Eigen::Vector3d(v.x, v.y, v.z);
    e.position_variance = m.pose.covariance[0] + m.pose.covariance[7] + m.pose.covariance[14];
    e.velocity_variance = m.twist.covariance[0] + m.twist.covariance[7] + m.twist.covariance[14];
    const std::string rejected = replanner->estimateReceived(e);
    if (!rejected.empty()) ROS_WARN_THROTTLE(1.0, "mission: rejected %s", rejected.c_str());
    lockstep->consumed("target/estimate", e.stamp);
    lockstep->report();
  });
  lockstep->consumes("target/estimate", [estimates] { return estimates.getNumPublishers() > 0; });
  bag->record<geometry_msgs::PoseStamped>(nh, "/target/mocap/pose");
  bag->record<geometry_msgs::PoseStamped>(nh, "/quad/mocap/pose");
  bag->record<sensor_msgs::Imu>(nh, "/quad/imu");
  for (const char* topic : {"/quad/attitude_cmd", "/quad/onboard/attitude_cmd"}) bag->record<qgm::AttitudeCommand>(nh, topic);
  bag->record<qgm::GripperCommand>(nh, "/quad/gripper/command");
  bag->record<qgm::OnboardStatus>(nh, "/quad/onboard/status");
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

MissionFlight::MissionFlight(ros::NodeHandle& nh, BagRecorder& bag, MissionViews& views, Mission& mission,
                             Replanner& replanner, const MissionNodeParams& config,
                             quad_grasp_planner::LockstepClient& lockstep)
    : bag_(bag),
      views_(views),
      mission_(mission),
      replanner_(replanner),
      config_(config),
      planner_(nh.serviceClient<qgm::PlanGrasp>("/plan_grasp")),
      set_target_(nh.serviceClient<qgm::SetTarget>("/quad/sim/set_target")),
      trajectory_(nh.advertise<qgm::GraspTrajectory>("/quad/trajectory", 1, true)),
      lockstep_(lockstep) {
  lockstep_.produces("quad/trajectory");
}

double MissionFlight::now() const { return lockstep_.enabled() ? lockstep_.now() : ros::Time::now().toSec(); }

bool MissionFlight::waitUntil(double t, const char* what) {
  if (lockstep_.enabled()) {
    // An instant already reached: keep holding the one held now (the end of the previous grasp, say), so
    // that the plan made next is made at it. Releasing it would let the simulator run on while the
    // planner works: its trajectory would start late.
    if (t <= now() + 1e-9) return ros::ok();
    return lockstep_.waitUntil(t);
  }
  return waitFor([&] { return ros::Time::now().toSec() >= t; }, config_.wait_timeout + t, what);
}

void MissionFlight::publishTrajectory(const qgm::GraspTrajectory& trajectory) {
  trajectory_.publish(trajectory);
  lockstep_.produced("quad/trajectory", static_cast<double>(++trajectories_));
}

bool MissionFlight::waitForServices(double timeout) {
  return waitFor([&] { return planner_.exists() && set_target_.exists(); }, timeout, "/plan_grasp and /quad/sim/set_target");
}

std::string MissionFlight::plan(const qgp::PlanRequest& request, qgm::PlanGrasp::Response* response, FlownPlan* flown) {
  qgm::PlanGrasp srv;
  srv.request = toMsg(request);
  if (!planner_.call(srv)) return "service call failed";
  *response = srv.response;
  if (!srv.response.success) return srv.response.message;
  return fromMsg(srv.response, flown);
}

bool MissionFlight::fly(GraspOutcome* outcome) {
  const qgp::ScenarioGrasp& grasp = mission_.current();
  qgp::PlanRequest request = mission_.request();
  const bool free = request.meeting == qgp::Meeting::kFree && !grasp.place;
  const double wait = config_.wait_timeout;
  // A maneuver start in sim time: plan plan_ahead before it.
  if (grasp.start_time > 0.0) {
    const double plan_at = grasp.start_time - config_.mission.plan_ahead;
    if (now() > plan_at) {
      ROS_WARN("mission: start_time %.3f s is less than plan_ahead (%.3f s) ahead of now (t = %.3f s)",
               grasp.start_time, config_.mission.plan_ahead, now());
    }
    if (!waitUntil(plan_at, "the maneuver's start time")) return false;
  } else if (!waitUntil(config_.mission.first_plan_at, "first_plan_at")) {
    return false;
  }
  double now = 0.0, start = 0.0;
  qgm::PlanGrasp::Response response;
  FlownPlan flown;
  for (int attempt = 1;; ++attempt) {
    now = this->now();
    start = std::max(grasp.start_time, now + config_.mission.start_delay);
    if (free) {
      // The target where the estimate says it will be at the maneuver's start: never the scenario's numbers.
      if (!waitFor([&] { return replanner_.estimate(this->now()).has_value(); }, wait, "a fresh /target/estimate", &lockstep_)) {
        *outcome = mission_.planningFailed("no fresh target estimate (/target/estimate)");
        return true;
      }
      now = this->now();
      start = std::max(grasp.start_time, now + config_.mission.start_delay);
      const TargetObservation target = *replanner_.estimate(now);
      request.target_position = target.at(start);
      request.target_velocity = target.velocity;
    }
    const std::string problem = plan(request, &response, &flown);
    if (!problem.empty()) {
      *outcome = mission_.planningFailed(problem);
      return true;
    }
    // A plan for a free meeting must arrive before its start (its meeting is timed from it).
    if (!free || this->now() < start) break;
    if (attempt == 3) {
      *outcome = mission_.planningFailed("three plans in a row arrived after their start (start_delay too short?)");
      return true;
    }
    ROS_WARN("mission: the plan arrived at t = %.3f s, after its start %.3f s (planning %.0f ms): planning again",
             this->now(), start, 1e3 * response.planning_time);
  }
  bag_.writeLatched("/mission/plan", ros::Time(this->now()), response);
  views_.addPlan(response, mission_.index());
  mission_.planned(now, flown, start);
  qgm::GraspTrajectory traj = response.trajectory;
  traj.header.stamp = ros::Time(mission_.startTime());
  if (!grasp.place && !free) {
    qgm::SetTarget st;  // the thesis' meeting: the carrier places the target to meet the plan
    st.request.stamp = ros::Time(mission_.startTime() + traj.grasp_time);
    st.request.position = qgp::toPointMsg(request.target_position);
    st.request.velocity = qgp::toVector3Msg(request.target_velocity);
    if (!set_target_.call(st) || !st.response.success) ROS_WARN("mission: could not place the target");
  }
  publishTrajectory(traj);
  if (free && config_.replan.enabled) replanner_.track(request, flown, mission_.startTime());
  // Sim instants compare with 1 ns of round-off, as the simulator's (a next instant 1e-16 s ahead of now
  // must not spin this loop at one instant).
  while (ros::ok() && this->now() < mission_.measureAt() - 1e-9) {
    if (replanner_.tracking()) replan();
    if (!lockstep_.enabled()) {
      ros::WallDuration(0.002).sleep();
      continue;
    }
    // The next check, or the next millisecond when the check is still due (a stale estimate): every
    // instant the mission holds is ahead of the last.
    double next = replanner_.tracking() ? std::min(replanner_.nextDue(), mission_.measureAt()) : mission_.measureAt();
    next = std::max(next, this->now() + 1e-3);
    if (!lockstep_.waitUntil(std::min(next, mission_.measureAt()))) return false;
  }
  if (!ros::ok()) return false;
  replanner_.stop();
  *outcome = mission_.finish(free && config_.replan.enabled ? &replanner_.stats() : nullptr);
  return true;
}

void MissionFlight::replan() {
  double splice = 0.0;
  std::optional<qgp::PlanRequest> request = replanner_.due(now(), &splice);
  if (!request) return;
  qgm::PlanGrasp::Response response;
  FlownPlan flown;
  std::string problem = plan(*request, &response, &flown);
  double planning = response.planning_time;
  if (!problem.empty() && request->mode == qgp::PlanMode::kFixed) {
    request->mode = qgp::PlanMode::kLocal;  // the flown closure no longer works here: re-optimise it
    problem = plan(*request, &response, &flown);
    flown.planning_time += planning;  // the latency is both calls'
  }
  if (!problem.empty()) {
    replanner_.refused();
    ROS_WARN("mission: re-plan for a splice at t = %.3f s refused (%s): flying the last good plan", splice, problem.c_str());
    return;
  }
  const std::string dropped = replanner_.answered(now(), splice, flown);
  if (!dropped.empty()) {
    ROS_WARN("mission: re-plan dropped: %s", dropped.c_str());
    return;
  }
  qgm::GraspTrajectory traj = response.trajectory;
  traj.header.stamp = ros::Time(splice);
  publishTrajectory(traj);
  mission_.spliced(splice, flown);
  bag_.writeLatched("/mission/replan", ros::Time(now()), response);
  ROS_DEBUG("mission: re-plan spliced at t = %.3f s, grasp at t = %.3f s", splice, splice + flown.grasp_time);
}

}  // namespace quad_bringup
