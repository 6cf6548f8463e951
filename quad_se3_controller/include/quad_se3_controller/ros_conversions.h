// Controller types <-> ROS messages and parameters (the one ROS-facing file of quad_se3_controller).
#pragma once

#include <geometry_msgs/PoseStamped.h>
#include <nav_msgs/Odometry.h>
#include <quad_grasp_msgs/AttitudeCommand.h>
#include <quad_grasp_msgs/GraspTrajectory.h>
#include <quad_grasp_msgs/GripperCommand.h>
#include <quad_grasp_msgs/TrackingReference.h>
#include <ros/node_handle.h>

#include "quad_grasp_planner/model_ros_conversions.h"

#include <deque>
#include <optional>
#include <string>
#include <vector>

#include "quad_se3_controller/base_station.h"
#include "quad_se3_controller/onboard_controller.h"
#include "quad_se3_controller/reference_trajectory.h"
#include "quad_se3_controller/se3_controller.h"
#include "quad_se3_controller/target_estimator.h"

namespace quad_se3_controller {

quad_grasp_msgs::AttitudeCommand toMsg(const AttitudeCommand& command, const Eigen::Quaterniond& measured);
AttitudeCommand fromMsg(const quad_grasp_msgs::AttitudeCommand& msg, Eigen::Quaterniond* measured);
// A base-station tick's outputs as sent at `now`: the command (stamped with the capture instant of the pose
// it is computed from) and the reference with its tracking errors (stamped now).
quad_grasp_msgs::AttitudeCommand commandMsg(const BaseStationOutput& out, double now);
quad_grasp_msgs::TrackingReference referenceMsg(const BaseStationOutput& out, double now);
// The base station's inputs from their messages (the base_station node and the in-process pipeline):
// a motion-capture pose received at `now` (BaseStation::mocapReceived's answer) and the target estimate.
bool mocapReceived(BaseStation* station, double now, const geometry_msgs::PoseStamped& pose);
void targetEstimateReceived(BaseStation* station, const nav_msgs::Odometry& estimate);
// A trajectory received at `now`, tracked from its header.stamp: "" when the station takes it, else why
// not (the message's own problems, then BaseStation::trajectoryReceived's).
std::string trajectoryReceived(BaseStation* station, double now, const quad_grasp_msgs::GraspTrajectory& msg);
// The gripper command of an action taken at sim time t.
quad_grasp_msgs::GripperCommand gripperCommandMsg(GripperAction action, double t);

// The onboard loop's end of the radio link, on the message types (the onboard_attitude node and the
// in-process pipeline): a command with deliver_at set (the link emulator in lockstep) is held until the
// IMU clock reaches it, one without is applied at once; non-finite commands are ignored; commands
// missing from the sequence are counted lost.
class OnboardInbox {
 public:
  explicit OnboardInbox(OnboardController* controller) : controller_(controller) {}
  // A command arrived; "" or why it was ignored or applied late (for the log).
  std::string received(const quad_grasp_msgs::AttitudeCommand& m);
  // The IMU sample at `now` [s]: the held commands due by then are applied, then the loop runs.
  OnboardOutput imu(double now, const Eigen::Vector3d& gyro_B, const Eigen::Vector3d& specific_force_B,
                    std::string* warning);
  long commands() const { return commands_; }
  long lost() const { return lost_; }

 private:
  std::string apply(const quad_grasp_msgs::AttitudeCommand& m, double now);
  OnboardController* controller_;
  std::deque<quad_grasp_msgs::AttitudeCommand> in_flight_;
  long last_sequence_ = -1, commands_ = 0, lost_ = 0;
  double latest_imu_ = 0.0;
};

// Where a plan put the target (its points' target positions): at the grasp instant, and its velocity.
// None for a trajectory without a closure or with fewer than two points.
std::optional<PlannedTarget> plannedTarget(const quad_grasp_msgs::GraspTrajectory& msg);

// The trajectory's points as reference samples; "" or what is wrong with them.
std::string fromMsg(const quad_grasp_msgs::GraspTrajectory& msg, ReferenceTrajectory* trajectory);

// Gains from the private namespace (quad_bringup/config/controller.yaml); keys missing keep the
// defaults of ControllerGains, malformed ones fail with their name.
bool loadGains(const quad_grasp_planner::ParamSource& pnh, ControllerGains* gains, std::string* why);

// The base station's parameters from its private namespace: a missing key keeps the documented default
// of BaseStationParams; a key of the wrong type or an invalid value fails with its name.
bool loadBaseStationParams(const quad_grasp_planner::ParamSource& pnh, BaseStationParams* params, std::string* why);

// The onboard loop's parameters from its private namespace (defaults: OnboardParams); a key of the wrong
// type or an invalid value fails with its name.
bool loadOnboardParams(const quad_grasp_planner::ParamSource& pnh, OnboardParams* params, std::string* why);

// The target tracker's parameters (target_estimator/* in its private namespace; defaults:
// TargetEstimatorParams); a key of the wrong type or an invalid value fails with its name.
bool loadTargetEstimatorParams(const quad_grasp_planner::ParamSource& pnh, TargetEstimatorParams* params, std::string* why);

// The estimate as /target/estimate: position and velocity (world axes) with their per-axis variances on
// the covariance diagonals (orientation: unknown, -1), stamped at the last accepted pose.
nav_msgs::Odometry toOdometryMsg(const TargetEstimate& estimate, const std::string& frame_id,
                                 const std::string& child_frame_id);

// Private parameters that no part of the controller reads (quad_bringup/config/controller.yaml is loaded
// into both nodes' namespaces, so either node knows the other's keys): a misspelled gain is reported, not
// silently replaced by its default. Returns them.
std::vector<std::string> warnUnknownControllerKeys(const quad_grasp_planner::ParamSource& pnh, const char* node);

}  // namespace quad_se3_controller
