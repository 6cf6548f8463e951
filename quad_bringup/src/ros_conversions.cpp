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
  m.meeting = qgp::toString(r.meeting);
  m.grasp_time_guess = r.grasp_time_guess;
  m.depart_duration_guess = r.depart_duration_guess;
  m.time_budget = r.time_budget;
  m.extra_control_points = r.extra_control_points;
  m.max_evaluations = r.max_evaluations;
  m.guess = qgp::toMsg(r.guess);
  m.min_grasp_duration = r.min_grasp_duration;
  m.sample_period = r.sample_period;
  m.approach_payload_mass = r.approach_payload_mass;
  m.depart_payload_mass = r.depart_payload_mass;
  m.depart_shape_guess = qgp::toShapeArray(r.depart_guess);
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
  m.replans = o.replans;
  m.replans_dropped = o.replans_dropped;
  m.replans_failed = o.replans_failed;
  m.replan_rate = o.replan_rate;
  m.replan_time_median = o.replan_time_median;
  m.replan_time_max = o.replan_time_max;
  m.meeting_shift = o.meeting_shift;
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
  plan->message = response.message;
  plan->sample_period = traj.sample_period > 0.0 ? traj.sample_period : 0.01;
  plan->closure_class = response.closure.closure_class;
  std::string why;
  if (!qgp::fromMsg(response.closure, "", &plan->closure, &why)) return "its closure: " + why;
  if (!qgp::fromShapeArray(response.depart_shape, &plan->depart_shape, &why)) return "its depart_shape: " + why;
  return "";
}

TargetObservation observationFromMsg(const nav_msgs::Odometry& m) {
  const auto& v = m.twist.twist.linear;
  TargetObservation e;
  e.stamp = m.header.stamp.toSec();
  e.position = qgp::toEigen(m.pose.pose.position);
  e.velocity = Eigen::Vector3d(v.x, v.y, v.z);
  e.position_variance = m.pose.covariance[0] + m.pose.covariance[7] + m.pose.covariance[14];
  e.velocity_variance = m.twist.covariance[0] + m.twist.covariance[7] + m.twist.covariance[14];
  return e;
}

namespace {

// A string parameter, if set; false (with why) when set to something else.
bool readString(const quad_grasp_planner::ParamSource& pnh, const char* name, std::string* value, std::string* why) {
  if (!pnh.hasParam(name) || pnh.getParam(name, *value)) return true;
  *why = pnh.resolveName(name) + " must be a string";
  return false;
}

}  // namespace

bool loadMissionNodeParams(const quad_grasp_planner::ParamSource& nh, const quad_grasp_planner::ParamSource& pnh, MissionNodeParams* params,
                           std::string* why) {
  MissionNodeParams p = *params;
  qgp::warnUnknownKeys(pnh, {"scenario_file", "bag", "start_delay", "plan_ahead", "first_plan_at", "settle_time", "wait_timeout", "controller_ns",
                             "payload_mass", "replan", "replan_rate", "commit_time", "splice_lead", "replan_mode",
                             "max_estimate_age", "max_estimate_jump", "replan_tolerance", "replan_sigmas", "replan_budget", "max_grasp_shift", "reoptimise_shift", "max_velocity_std",
                             "replan_evaluations", "plan_evaluations"},
                       "mission");
  std::string replan_mode = qgp::toString(p.replan.mode);
  long replan_evaluations = p.replan.replan_evaluations, plan_evaluations = p.mission.plan_evaluations;
  if ((pnh.hasParam("replan") && !pnh.getParam("replan", p.replan.enabled)) ||
      !readString(pnh, "replan_mode", &replan_mode, why) || !qgp::parsePlanMode(replan_mode, &p.replan.mode) ||
      !qgp::readNumbers(pnh,
                        {{"replan_rate", &p.replan.rate},
                         {"commit_time", &p.replan.commit_time},
                         {"splice_lead", &p.replan.splice_lead},
                         {"max_estimate_age", &p.replan.max_estimate_age},
                         {"max_estimate_jump", &p.replan.max_estimate_jump},
                         {"replan_tolerance", &p.replan.replan_tolerance},
                         {"replan_budget", &p.replan.replan_budget},
                         {"max_grasp_shift", &p.replan.max_grasp_shift},
                         {"reoptimise_shift", &p.replan.reoptimise_shift},
                         {"max_velocity_std", &p.replan.max_velocity_std},
                         {"replan_sigmas", &p.replan.replan_sigmas}},
                        why) ||
      !qgp::readIntegers(pnh,
                         {{"replan_evaluations", &replan_evaluations, -1, 100000000},
                          {"plan_evaluations", &plan_evaluations, 0, 100000000}},
                         why)) {
    if (why->empty()) *why = pnh.resolveName("replan") + " must be a boolean, " + pnh.resolveName("replan_mode") + " fixed or local";
    return false;
  }
  p.replan.replan_evaluations = static_cast<int>(replan_evaluations);
  p.mission.plan_evaluations = static_cast<int>(plan_evaluations);
  if (!readString(pnh, "scenario_file", &p.scenario_file, why) || !readString(pnh, "bag", &p.bag, why) ||
      !readString(pnh, "controller_ns", &p.controller_ns, why) ||
      !qgp::readNumbers(pnh,
                        {{"start_delay", &p.mission.start_delay},
                         {"plan_ahead", &p.mission.plan_ahead},
                         {"first_plan_at", &p.mission.first_plan_at},
                         {"settle_time", &p.mission.settle_time},
                         {"wait_timeout", &p.wait_timeout}},
                        why)) {
    return false;
  }
  // The payload the vehicle carries is the base station's belief unless the mission is told otherwise.
  const quad_grasp_planner::ParamSource controller = nh.at(p.controller_ns);
  if (!qgp::readNumbers(controller,
                        {{"believed_payload_mass", &p.mission.payload_mass},
                         {"max_splice_position_jump", &p.replan.max_splice_position_jump},
                         {"max_splice_velocity_jump", &p.replan.max_splice_velocity_jump}},
                        why) ||
      !qgp::readNumbers(pnh, {{"payload_mass", &p.mission.payload_mass}}, why)) {
    return false;
  }
  if (p.scenario_file.empty()) {
    *why = pnh.resolveName("scenario_file") + " is not set (a scenario YAML path, DESIGN.md section 3)";
    return false;
  }
  if (!(p.wait_timeout > 0.0)) {
    *why = pnh.resolveName("wait_timeout") + " must be > 0";
    return false;
  }
  *why = p.mission.validate();
  if (why->empty()) *why = p.replan.validate();
  if (!why->empty()) return false;
  *params = p;
  return true;
}

}  // namespace quad_bringup
