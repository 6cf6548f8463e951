// ROS conversions of the vehicle model alone (library quad_grasp_planner_model_ros: no planner, no
// NLopt): what the controller's and the simulator's nodes need of the planner package.
#pragma once

#include <geometry_msgs/Point.h>
#include <geometry_msgs/Vector3.h>
#include <quad_grasp_msgs/TrajectoryPoint.h>
#include <ros/node_handle.h>

#include <Eigen/Core>
#include <string>

#include "quad_grasp_planner/trajectory_sample.h"
#include "quad_grasp_planner/vehicle_params.h"

namespace quad_grasp_planner {

Eigen::Vector3d toEigen(const geometry_msgs::Point& p);
Eigen::Vector3d toEigen(const geometry_msgs::Vector3& v);
geometry_msgs::Point toPointMsg(const Eigen::Vector3d& p);
geometry_msgs::Vector3 toVector3Msg(const Eigen::Vector3d& v);

quad_grasp_msgs::TrajectoryPoint toMsg(const TrajectorySample& sample);

// Reads the vehicle parameters (quad_bringup/config/vehicle.yaml) from the nearest `vehicle` map at or
// above nh's namespace (vehicleNamespace(): the launch files load it once, at /vehicle). Every entry is
// required: false, with the missing or invalid parameter's name in *why.
bool loadVehicleParams(const ros::NodeHandle& nh, VehicleParams* vehicle, std::string* why);

}  // namespace quad_grasp_planner
