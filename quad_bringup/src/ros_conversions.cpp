#include "quad_bringup/ros_conversions.h"

#include "quad_grasp_planner/ros_conversions.h"
#include "quad_se3_controller/ros_conversions.h"

namespace quad_bringup {

namespace qgp = quad_grasp_planner;

quad_grasp_msgs::PlanGrasp::Request toMsg(const qgp::PlanRequest& r) {
  quad_grasp_msgs::PlanGrasp::Request m;
  m.initial = qgp::toFlatStateMsg(r.initial);
  m.final = qgp::toFlatStateMsg(r.final);
  m.target_position = qgp::toPointMsg(r.target_position);
  m.target_velocity = qgp::toVector3Msg(r.target_velocity);
  m.closure_class = qgp::toString(r.closure_class);
  m.mode = qgp::toString(r.mode);
  m.guess = qgp::toMsg(r.guess);
  m.min_grasp_duration = r.min_grasp_duration;
  m.sample_period = r.sample_period;
  m.approach_payload_mass = r.approach_payload_mass;
  m.depart_payload_mass = r.depart_payload_mass;
  return m;
}

quad_grasp_msgs::MissionResult toMsg(const GraspOutcome& o) {
  quad_grasp_msgs::MissionResult m;
  m.grasp = o.grasp;
  m.grasps = o.grasps;
  m.place = o.place;
  m.success = o.success;
  m.holding = o.holding;
  m.max_closure_error = o.max_closure_error;
  m.rms_tracking_error = o.rms_tracking_error;
  m.final_hover_error = o.final_hover_error;
  m.saturated_time = o.saturated_time;
  m.total_time = o.total_time;
  m.planning_time = o.planning_time;
  m.message = o.message;
  return m;
}

std::string fromMsg(const quad_grasp_msgs::PlanGrasp::Response& response, FlownPlan* plan) {
  const auto& traj = response.trajectory;
  const std::string problem = quad_se3_controller::fromMsg(traj, &plan->body);
  if (!problem.empty()) return problem;
  plan->target.clear();
  for (const auto& p : traj.points) plan->target.push_back({p.time_from_start.toSec(), qgp::toEigen(p.target_position)});
  plan->grasp_time = traj.grasp_time;
  plan->grasp_duration = traj.grasp_duration;
  plan->duration = traj.duration;
  plan->planning_time = response.planning_time;
  plan->closure_class = response.closure.closure_class;
  return "";
}

}  // namespace quad_bringup
