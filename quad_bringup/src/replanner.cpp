#include "quad_bringup/replanner.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace quad_bringup {

namespace qgp = quad_grasp_planner;

std::string ReplanParams::validate() const {
  if (!(rate > 0.0) || !std::isfinite(rate)) return "replan_rate must be > 0 Hz";
  if (!(commit_time >= 0.0)) return "commit_time must be >= 0 s";
  if (!(splice_lead > 0.0)) return "splice_lead must be > 0 s";
  if (!(replan_budget > 0.0) || replan_budget >= splice_lead) return "replan_budget must be in (0, splice_lead) s";
  if (replan_evaluations < 0) return "replan_evaluations must be >= 0 (0: the wall-clock replan_budget)";
  if (!(max_estimate_age > 0.0)) return "max_estimate_age must be > 0 s";
  if (!(max_estimate_jump > 0.0)) return "max_estimate_jump must be > 0 m";
  if (!(max_velocity_std > 0.0)) return "max_velocity_std must be > 0 m/s";
  if (!(replan_tolerance >= 0.0) || !(replan_sigmas >= 0.0)) return "replan_tolerance and replan_sigmas must be >= 0";
  if (!(max_grasp_shift > 0.0)) return "max_grasp_shift must be > 0 s";
  if (!(reoptimise_shift > 0.0)) return "reoptimise_shift must be > 0 s";
  if (!(max_splice_position_jump >= 0.0) || !(max_splice_velocity_jump >= 0.0)) return "splice jump limits must be >= 0";
  if (mode == qgp::PlanMode::kGlobal) return "replan_mode must be fixed or local (a re-plan is warm-started)";
  return "";
}

double ReplanStats::rate() const {
  const int ticks = checks + requests;
  return ticks >= 2 && last_check > first_check ? (ticks - 1) / (last_check - first_check) : 0.0;
}

Eigen::Vector3d meetingPoint(const FlownPlan& plan) {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  interpolate(plan.target, plan.grasp_time, &p);
  return p;
}

std::string Replanner::estimateReceived(const TargetObservation& e) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!std::isfinite(e.stamp) || !e.position.allFinite() || !e.velocity.allFinite() ||
      !(e.position_variance >= 0.0) || !(e.velocity_variance >= 0.0) || !std::isfinite(e.velocity_variance)) {
    return "a non-finite target estimate";
  }
  if (estimate_) {
    if (e.stamp <= estimate_->stamp) return "a target estimate not newer than the last one";
    const double jump = (e.position - estimate_->at(e.stamp)).norm();
    if (jump > params_.max_estimate_jump) {
      std::ostringstream s;
      s << "a target estimate " << jump << " m from the previous one's prediction (limit " << params_.max_estimate_jump
        << " m)";
      // A track that was lost and found again elsewhere starts over once the old one is stale.
      if (e.stamp - estimate_->stamp <= params_.max_estimate_age) return s.str();
    }
  }
  estimate_ = e;
  return "";
}

std::optional<TargetObservation> Replanner::estimate(double now) const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!estimate_ || now - estimate_->stamp > params_.max_estimate_age) return std::nullopt;
  if (estimate_->velocity_variance > params_.max_velocity_std * params_.max_velocity_std) return std::nullopt;
  return estimate_;
}

void Replanner::track(const qgp::PlanRequest& request, const FlownPlan& plan, double start) {
  request_ = request;
  plan_ = plan;
  start_ = start;
  next_due_ = start;
  tracking_ = params_.enabled;
  stats_ = ReplanStats();
  first_meeting_ = meeting_ = meetingPoint(plan);
}

std::optional<qgp::PlanRequest> Replanner::due(double now, double* splice) {
  if (!tracking_ || now < next_due_ - 1e-9) return std::nullopt;  // 1 ns: round-off of sim instants
  // The splice on the flown plan's sample grid, splice_lead ahead.
  const double period = plan_.sample_period > 0.0 ? plan_.sample_period : 0.01;
  const double t = std::ceil((now + params_.splice_lead - start_) / period - 1e-9) * period;
  if (t > plan_.grasp_time - params_.commit_time) {
    tracking_ = false;  // committed: the closure is flown as planned
    return std::nullopt;
  }
  const std::optional<TargetObservation> target = estimate(now);
  if (!target) return std::nullopt;  // no plan from a stale estimate; try at the next tick
  next_due_ = now + 1.0 / params_.rate;
  if (stats_.first_check < 0.0) stats_.first_check = now;
  stats_.last_check = now;
  const double t_g = start_ + plan_.grasp_time;
  const double miss = (target->at(t_g) - meeting_).norm();
  if (miss <= std::max(params_.replan_tolerance, params_.replan_sigmas * target->sigmaAt(t_g))) {
    ++stats_.checks;  // the flown plan still meets the target as predicted
    return std::nullopt;
  }
  qgp::PlanRequest r = request_;
  r.initial = qgp::FlatBoundary::fromFlatOutput(plan_.body.at(t));
  r.meeting = qgp::Meeting::kFree;
  r.target_position = target->at(start_ + t);
  r.target_velocity = target->velocity;
  r.grasp_time_guess = plan_.grasp_time - t;
  r.depart_duration_guess = plan_.duration - plan_.grasp_time - plan_.grasp_duration;
  r.depart_guess = plan_.depart_shape;
  r.mode = params_.mode;
  if (params_.replan_evaluations > 0) {
    r.max_evaluations = params_.replan_evaluations;  // the server's wall budget stays as a backstop (10 s in lockstep)
  } else {
    r.time_budget = params_.replan_budget;
  }
  r.guess = plan_.closure;
  r.closure_class = plan_.closure.closure_class == qgp::ClosureClass::kVertical ? qgp::ClassChoice::kVertical
                                                                                : qgp::ClassChoice::kHorizontal;
  *splice = start_ + t;
  if (stats_.requests == 0) stats_.first_request = now;
  stats_.last_request = now;
  ++stats_.requests;
  return r;
}

std::pair<double, double> Replanner::moves(double splice, const FlownPlan& plan) const {
  return {splice + plan.grasp_time - (start_ + plan_.grasp_time), splice + plan.duration - (start_ + plan_.duration)};
}

double Replanner::shift(double splice, const FlownPlan& plan) const {
  const auto [grasp, end] = moves(splice, plan);
  return std::max(std::abs(grasp), end);
}

std::string Replanner::ask(qgp::PlanRequest request, double splice, const PlanCall& call, FlownPlan* plan) const {
  std::string problem = call(request, plan);
  if (request.mode != qgp::PlanMode::kFixed) return problem;
  if (problem.empty() && shift(splice, *plan) <= params_.reoptimise_shift) return "";
  const FlownPlan fixed = *plan;
  const std::string refused = problem;
  request.mode = qgp::PlanMode::kLocal;
  problem = call(request, plan);
  if (refused.empty() && (!problem.empty() || shift(splice, fixed) <= shift(splice, *plan))) {
    const double local = plan->planning_time;
    *plan = fixed;
    plan->planning_time += local;
    return "";
  }
  plan->planning_time += fixed.planning_time;
  return problem;
}

std::string Replanner::answered(double now, double splice, const FlownPlan& plan) {
  stats_.planning_times.push_back(plan.planning_time);
  std::ostringstream why;
  if (now >= splice) {
    ++stats_.dropped;
    why << "it came back at t = " << now << " s, after its splice instant " << splice << " s";
    return why.str();
  }
  const qgp::FlatOutput flown = plan_.body.at(splice - start_), first = plan.body.front().flat;
  const double dp = (first.position - flown.position).norm(), dv = (first.velocity - flown.velocity).norm();
  if (dp > params_.max_splice_position_jump || dv > params_.max_splice_velocity_jump) {
    ++stats_.dropped;
    why << "it starts " << 1e3 * dp << " mm and " << 1e2 * dv << " cm/s from the flown plan at its splice";
    return why.str();
  }
  if (plan.grasp_time < params_.commit_time) {
    // No re-plan within commit_time of t_g: the new plan's t_g counts as much as the flown one's (a
    // re-plan that moved the meeting earlier left the gripper 0.49 s to settle: 26 mm).
    ++stats_.dropped;
    why << "it grasps " << plan.grasp_time << " s after its splice, within commit_time (" << params_.commit_time
        << " s)";
    return why.str();
  }
  if (shift(splice, plan) > params_.max_grasp_shift) {
    const auto [grasp, longer] = moves(splice, plan);
    ++stats_.dropped;
    why << "it moves the grasp instant by " << grasp << " s and the maneuver's end by " << longer << " s (limit "
        << params_.max_grasp_shift << " s)";
    return why.str();
  }
  const Eigen::Vector3d meeting = meetingPoint(plan);
  stats_.max_meeting_step = std::max(stats_.max_meeting_step, (meeting - meeting_).norm());
  meeting_ = meeting;
  stats_.meeting_shift = (meeting - first_meeting_).norm();
  plan_ = plan;
  start_ = splice;
  ++stats_.spliced;
  return "";
}

}  // namespace quad_bringup
