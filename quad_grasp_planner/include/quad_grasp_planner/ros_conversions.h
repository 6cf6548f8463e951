// The one place where planner types meet ROS messages and parameters (free functions). Those of the
// vehicle model alone, which the controller and the simulator use, are in model_ros_conversions.h.
#pragma once

#include <ros/node_handle.h>

#include <quad_grasp_msgs/ClosureParameters.h>
#include <quad_grasp_msgs/FlatState.h>
#include <quad_grasp_msgs/GraspTrajectory.h>
#include <quad_grasp_msgs/PlanGrasp.h>
#include <string>
#include <vector>

#include "quad_grasp_planner/grasp_planner.h"
#include "quad_grasp_planner/model_ros_conversions.h"

namespace quad_grasp_planner {

FlatBoundary fromMsg(const quad_grasp_msgs::FlatState& msg);
quad_grasp_msgs::FlatState toFlatStateMsg(const FlatOutput& flat);
quad_grasp_msgs::FlatState toFlatStateMsg(const FlatBoundary& flat);

// An empty closure_class defaults to `fallback_class` ("horizontal" when that is auto/empty).
bool fromMsg(const quad_grasp_msgs::ClosureParameters& msg, const std::string& fallback_class,
             ClosureParams* params, std::string* why);
quad_grasp_msgs::ClosureParameters toMsg(const ClosureParams& params);

// A transfer's free shape as the service carries it (PlanGrasp's depart_shape): [] for an empty one.
std::vector<double> toShapeArray(const TransferShape& shape);
// And back: [] is empty; false, with why, for an array that is not one.
bool fromShapeArray(const std::vector<double>& array, TransferShape* shape, std::string* why);

// Request -> planner request; false (with why) only for a guess that cannot be parsed. Everything
// else is validated by GraspPlanner::validate().
bool fromMsg(const quad_grasp_msgs::PlanGrasp::Request& msg, PlanRequest* request, std::string* why);

// Fills every response field from a plan (success, message, trajectory with header.frame_id "world"
// and a zero stamp: start on receipt).
void toMsg(const PlanResult& plan, quad_grasp_msgs::PlanGrasp::Response* response);

// The plan_grasp service's answer to `req` by `planner` (a request that does not parse is answered with
// success = false and why); the plan, for the caller's log.
PlanResult answerPlanGrasp(const GraspPlanner& planner, const quad_grasp_msgs::PlanGrasp::Request& req,
                           quad_grasp_msgs::PlanGrasp::Response* res);

// The plan_grasp_server's options from its private namespace (~time_budget, ~max_transfer_duration,
// ~max_grasp_duration, ~rotor_force_margin, ~transfer_extra_points, ~transfer_extra_yaw_points, ~max_tilt,
// ~min_height, ~island_extra_points; unknown keys are warned about) for `vehicle`. False, with why, for
// a key of the wrong type or a value out of range (a margin that leaves no rotor range, say).
bool loadPlannerOptions(const ParamSource& pnh, const VehicleParams& vehicle, PlannerOptions* options, std::string* why);

}  // namespace quad_grasp_planner
