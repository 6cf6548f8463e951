// The one place where planner types meet ROS messages and parameters (free functions).
#pragma once

#include <ros/node_handle.h>

#include <quad_grasp_msgs/ClosureParameters.h>
#include <quad_grasp_msgs/FlatState.h>
#include <quad_grasp_msgs/GraspTrajectory.h>
#include <quad_grasp_msgs/PlanGrasp.h>
#include <quad_grasp_msgs/TrajectoryPoint.h>
#include <string>

#include "quad_grasp_planner/grasp_planner.h"
#include "quad_grasp_planner/vehicle_params.h"

namespace quad_grasp_planner {

Eigen::Vector3d toEigen(const geometry_msgs::Point& p);
Eigen::Vector3d toEigen(const geometry_msgs::Vector3& v);
geometry_msgs::Point toPointMsg(const Eigen::Vector3d& p);
geometry_msgs::Vector3 toVector3Msg(const Eigen::Vector3d& v);

FlatBoundary fromMsg(const quad_grasp_msgs::FlatState& msg);
quad_grasp_msgs::FlatState toFlatStateMsg(const FlatOutput& flat);
quad_grasp_msgs::FlatState toFlatStateMsg(const FlatBoundary& flat);

// An empty closure_class defaults to `fallback_class` ("horizontal" when that is auto/empty).
bool fromMsg(const quad_grasp_msgs::ClosureParameters& msg, const std::string& fallback_class,
             ClosureParams* params, std::string* why);
quad_grasp_msgs::ClosureParameters toMsg(const ClosureParams& params);

// Request -> planner request; false (with why) only for a guess that cannot be parsed. Everything
// else is validated by GraspPlanner::validate().
bool fromMsg(const quad_grasp_msgs::PlanGrasp::Request& msg, PlanRequest* request, std::string* why);

quad_grasp_msgs::TrajectoryPoint toMsg(const TrajectorySample& sample);
// Fills every response field from a plan (success, message, trajectory with header.frame_id "world"
// and a zero stamp: start on receipt).
void toMsg(const PlanResult& plan, quad_grasp_msgs::PlanGrasp::Response* response);

// Reads the vehicle parameters under `<nh namespace>/vehicle/` (quad_bringup/config/vehicle.yaml).
// Every entry is required: false, with the missing or invalid parameter's name in *why.
bool loadVehicleParams(const ros::NodeHandle& nh, VehicleParams* vehicle, std::string* why);

}  // namespace quad_grasp_planner
