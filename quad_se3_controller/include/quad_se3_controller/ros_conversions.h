// Controller types <-> ROS messages and parameters (the one ROS-facing file of quad_se3_controller).
#pragma once

#include <quad_grasp_msgs/AttitudeCommand.h>
#include <nav_msgs/Odometry.h>
#include <quad_grasp_msgs/GraspTrajectory.h>
#include <quad_grasp_msgs/TrackingReference.h>
#include <ros/node_handle.h>

#include "quad_grasp_planner/param_source.h"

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
