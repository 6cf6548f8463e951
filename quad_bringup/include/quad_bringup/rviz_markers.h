// What the mission shows in RViz (config/grasp.rviz): the plan of each grasp, a model of the vehicle
// with its gripper arm and of the target (frame-locked markers that follow tf), and the flown paths.
#pragma once

#include <nav_msgs/Path.h>
#include <quad_grasp_msgs/PlanGrasp.h>
#include <visualization_msgs/MarkerArray.h>

#include <string>
#include <vector>

#include "quad_bringup/grasp_metrics.h"
#include "quad_grasp_planner/vehicle_params.h"

namespace quad_bringup {

// Markers of grasp number `grasp` (0-based; ids do not collide across grasps): the planned body path,
// the gripper's arc during the closure, the circle the body describes about the meeting point
// (thesis 6.1 / 6.2) at t_g, the planned target path, and the meeting point.
visualization_msgs::MarkerArray planMarkers(const quad_grasp_msgs::PlanGrasp::Response& plan, int grasp,
                                            double gripper_radius);

// The quadrotor (body, arms, rotor discs, rotor 1 in red marks +x) and its gripper arm out to the
// gripper centre, in `body_frame`; the target as a small box in `target_frame`. Frame-locked, so RViz
// moves them with tf, live and on replay.
visualization_msgs::MarkerArray vehicleMarkers(const quad_grasp_planner::VehicleParams& vehicle,
                                               const std::string& body_frame, const std::string& target_frame);

// A path in `frame` from time-ordered samples, keeping one every `spacing` [s] (and the last).
nav_msgs::Path pathMsg(const std::vector<TimedPoint>& samples, double spacing, const std::string& frame);

}  // namespace quad_bringup
