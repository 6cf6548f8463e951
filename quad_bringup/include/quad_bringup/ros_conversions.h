// The mission's types <-> ROS messages and parameters (the ROS-facing conversions of quad_bringup).
#pragma once

#include <nav_msgs/Odometry.h>
#include <quad_grasp_msgs/MissionResult.h>
#include <quad_grasp_msgs/PlanGrasp.h>

#include <ros/node_handle.h>

#include "quad_grasp_planner/model_ros_conversions.h"

#include <string>

#include "quad_bringup/mission.h"
#include "quad_bringup/replanner.h"

namespace quad_bringup {

quad_grasp_msgs::PlanGrasp::Request toMsg(const quad_grasp_planner::PlanRequest& request);
quad_grasp_msgs::MissionResult toMsg(const GraspOutcome& outcome);
// The plan as the mission flies it; "" or what is wrong with its trajectory.
std::string fromMsg(const quad_grasp_msgs::PlanGrasp::Response& response, FlownPlan* plan);

// A /target/estimate (the target tracker's Odometry) as the re-planner takes it: the covariance diagonals
// summed over the axes.
TargetObservation observationFromMsg(const nav_msgs::Odometry& m);

// Everything the mission node reads from its private namespace.
struct MissionNodeParams {
  MissionParams mission;
  ReplanParams replan;                                // ~replan, ~replan_rate, ~commit_time, ~splice_lead,
                                                      // ~replan_mode, ~max_estimate_age, ~max_estimate_jump
  std::string scenario_file;                          // required
  std::string bag;                                    // "" = record none
  std::string controller_ns = "/quad/base_station";   // where believed_payload_mass is read when
                                                      // ~payload_mass is not set
  double wait_timeout = 60.0;                         // for /clock, the planner, sim and controller [wall s]
};

// ~scenario_file, ~bag, ~start_delay, ~settle_time, ~wait_timeout, ~controller_ns, ~payload_mass and the
// re-planning keys (the splice limits are the base station's, under ~controller_ns); unknown keys are
// warned about. False, with why, for a key of the wrong type or values MissionParams refuses.
bool loadMissionNodeParams(const quad_grasp_planner::ParamSource& nh, const quad_grasp_planner::ParamSource& pnh, MissionNodeParams* params,
                           std::string* why);

}  // namespace quad_bringup
