#include "quad_grasp_planner/ros_conversions.h"

#include <Eigen/Geometry>
#include <vector>

namespace quad_grasp_planner {

FlatBoundary fromMsg(const quad_grasp_msgs::FlatState& msg) {
  FlatBoundary b;
  b.position = toEigen(msg.position);
  b.velocity = toEigen(msg.velocity);
  b.acceleration = toEigen(msg.acceleration);
  b.jerk = toEigen(msg.jerk);
  b.yaw = msg.yaw;
  b.yaw_rate = msg.yaw_rate;
  return b;
}

quad_grasp_msgs::FlatState toFlatStateMsg(const FlatBoundary& b) {
  quad_grasp_msgs::FlatState m;
  m.position = toPointMsg(b.position);
  m.velocity = toVector3Msg(b.velocity);
  m.acceleration = toVector3Msg(b.acceleration);
  m.jerk = toVector3Msg(b.jerk);
  m.yaw = b.yaw;
  m.yaw_rate = b.yaw_rate;
  return m;
}

quad_grasp_msgs::FlatState toFlatStateMsg(const FlatOutput& f) {
  return toFlatStateMsg(FlatBoundary::fromFlatOutput(f));
}

bool fromMsg(const quad_grasp_msgs::ClosureParameters& msg, const std::string& fallback_class,
             ClosureParams* p, std::string* why) {
  std::string cls = msg.closure_class;
  if (cls.empty()) cls = (fallback_class.empty() || fallback_class == "auto") ? "horizontal" : fallback_class;
  if (!parseClosureClass(cls, &p->closure_class)) {
    *why = "unknown guess.closure_class '" + cls + "' (expected horizontal or vertical)";
    return false;
  }
  p->zeta = msg.zeta;
  p->xi = msg.xi;
  p->xi_rate = msg.xi_rate;
  p->duration = msg.duration;
  p->direction = msg.direction < 0 ? -1 : 1;
  return true;
}

quad_grasp_msgs::ClosureParameters toMsg(const ClosureParams& p) {
  quad_grasp_msgs::ClosureParameters m;
  m.closure_class = toString(p.closure_class);
  m.zeta = p.zeta;
  m.xi = p.xi;
  m.xi_rate = p.xi_rate;
  m.duration = p.duration;
  m.direction = static_cast<int8_t>(p.direction);
  return m;
}

bool fromMsg(const quad_grasp_msgs::PlanGrasp::Request& msg, PlanRequest* r, std::string* why) {
  r->initial = fromMsg(msg.initial);
  r->final = fromMsg(msg.final);
  r->target_position = toEigen(msg.target_position);
  r->target_velocity = toEigen(msg.target_velocity);
  if (!parseClassChoice(msg.closure_class, &r->closure_class)) {
    *why = "unknown closure_class '" + msg.closure_class + "' (expected auto, horizontal or vertical)";
    return false;
  }
  if (!parsePlanMode(msg.mode, &r->mode)) {
    *why = "unknown mode '" + msg.mode + "' (expected global, local, fixed or transfer)";
    return false;
  }
  if (!parseMeeting(msg.meeting, &r->meeting)) {
    *why = "unknown meeting '" + msg.meeting + "' (expected fixed or free)";
    return false;
  }
  r->grasp_time_guess = msg.grasp_time_guess;
  r->depart_duration_guess = msg.depart_duration_guess;
  r->time_budget = msg.time_budget;
  r->extra_control_points = msg.extra_control_points;
  r->max_evaluations = msg.max_evaluations;
  r->min_grasp_duration = msg.min_grasp_duration;
  r->sample_period = msg.sample_period;
  r->approach_payload_mass = msg.approach_payload_mass;
  r->depart_payload_mass = msg.depart_payload_mass;
  if (r->mode == PlanMode::kTransfer) return true;  // no closure: the guess is not read
  // A global request may leave the guess empty (all zeros): then it has no guess to refine.
  const bool empty_guess = msg.guess.closure_class.empty() && msg.guess.duration == 0.0 &&
                           msg.guess.zeta == 0.0 && msg.guess.xi == 0.0 && msg.guess.xi_rate == 0.0;
  if (empty_guess && r->mode == PlanMode::kGlobal) {
    r->guess.duration = 0.0;
    return true;
  }
  return fromMsg(msg.guess, msg.closure_class, &r->guess, why);
}

void toMsg(const PlanResult& plan, quad_grasp_msgs::PlanGrasp::Response* res) {
  res->success = plan.success;
  res->message = plan.message;
  res->planning_time = plan.planning_time;
  if (!plan.success) return;
  quad_grasp_msgs::GraspTrajectory& t = res->trajectory;
  t.header.frame_id = "world";
  t.header.stamp = ros::Time(0);
  t.sample_period = plan.sample_period;
  t.grasp_time = plan.graspTime();
  t.grasp_duration = plan.grasp_duration;
  t.duration = plan.totalDuration();
  t.points.reserve(plan.samples.size());
  for (const TrajectorySample& s : plan.samples) t.points.push_back(toMsg(s));
  res->closure = toMsg(plan.closure);
  res->grasp_start = toFlatStateMsg(plan.grasp_start);
  res->grasp_end = toFlatStateMsg(plan.grasp_end);
}

}  // namespace quad_grasp_planner
