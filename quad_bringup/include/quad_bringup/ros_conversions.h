// The mission's types <-> ROS messages (the ROS-facing conversions of quad_bringup).
#pragma once

#include <quad_grasp_msgs/MissionResult.h>
#include <quad_grasp_msgs/PlanGrasp.h>

#include <string>

#include "quad_bringup/mission.h"

namespace quad_bringup {

quad_grasp_msgs::PlanGrasp::Request toMsg(const quad_grasp_planner::PlanRequest& request);
quad_grasp_msgs::MissionResult toMsg(const GraspOutcome& outcome);
// The plan as the mission flies it; "" or what is wrong with its trajectory.
std::string fromMsg(const quad_grasp_msgs::PlanGrasp::Response& response, FlownPlan* plan);

}  // namespace quad_bringup
