#include "quad_bringup/mission.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "quad_bringup/replanner.h"

namespace quad_bringup {

namespace qgp = quad_grasp_planner;

std::string MissionParams::validate() const {
  if (!(start_delay >= 0.0)) return "start_delay must be >= 0 s";
  if (!(plan_ahead >= 0.0)) return "plan_ahead must be >= 0 s";
  if (!(first_plan_at >= 0.0)) return "first_plan_at must be >= 0 s";
  if (!(settle_time >= 0.0)) return "settle_time must be >= 0 s";
  if (!(payload_mass >= 0.0)) return "payload_mass must be >= 0 kg";
  if (plan_evaluations < 0) return "plan_evaluations must be >= 0 (0: the server's wall-clock budget)";
  return "";
}

namespace {

// The shift held at time t (each sample holds until the next one; none before the first).
Eigen::Vector3d shiftAt(const std::vector<TimedPoint>& shifts, double t) {
  const auto after = std::upper_bound(shifts.begin(), shifts.end(), t, [](double x, const TimedPoint& p) { return x < p.t; });
  return after == shifts.begin() ? Eigen::Vector3d::Zero() : (after - 1)->value;
}

}  // namespace

Mission::Mission(std::vector<qgp::ScenarioGrasp> grasps, const qgp::VehicleParams& vehicle, const MissionParams& params)
    : grasps_(std::move(grasps)), vehicle_(vehicle), params_(params), r_g_b_(vehicle.gripperOffsetBody()) {
  for (qgp::ScenarioGrasp& g : grasps_) qgp::setPayload(params.payload_mass, &g);
}

qgp::PlanRequest Mission::request() const {
  qgp::PlanRequest r = current().request;
  if (current().chained && index_ > 0) r.initial = grasps_[index_ - 1].request.final;
  return r;
}

void Mission::groundTruth(double t, const Eigen::Vector3d& position, const Eigen::Quaterniond& attitude) {
  std::lock_guard<std::mutex> lock(mutex_);
  body_.push_back({t, position});
  attitude_.push_back(attitude);
}

void Mission::rotorCommand(double t, const Eigen::Vector4d& forces) {
  const bool at_limit = (forces.array() <= vehicle_.min_rotor_force + 1e-6).any() ||
                        (forces.array() >= vehicle_.max_rotor_force - 1e-6).any();
  std::lock_guard<std::mutex> lock(mutex_);
  rotor_at_limit_.emplace_back(t, at_limit);
}

void Mission::gripperState(bool holding) {
  std::lock_guard<std::mutex> lock(mutex_);
  holding_ = holding;
}

bool Mission::haveGroundTruth() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return !body_.empty();
}

void Mission::flownPaths(std::vector<TimedPoint>* body, std::vector<TimedPoint>* gripper) const {
  std::lock_guard<std::mutex> lock(mutex_);
  *body = body_;
  gripper->clear();
  for (size_t k = 0; k < body_.size(); ++k) gripper->push_back({body_[k].t, body_[k].value + attitude_[k] * r_g_b_});
}

void Mission::targetTruth(double t, const Eigen::Vector3d& position) {
  std::lock_guard<std::mutex> lock(mutex_);
  target_truth_.push_back({t, position});
}

void Mission::referenceShift(double t, const Eigen::Vector3d& shift) {
  std::lock_guard<std::mutex> lock(mutex_);
  // Samples in time order; a run of zeros is kept as its first sample only.
  if (!shifts_.empty() && t < shifts_.back().t) return;
  if (shift.isZero(0.0) && (shifts_.empty() || shifts_.back().value.isZero(0.0))) return;
  shifts_.push_back({t, shift});
}

void Mission::planned(double now, FlownPlan plan, double start) {
  plan_ = std::move(plan);
  t0_ = start > 0.0 ? start : now + params_.start_delay;
  flown_ = {{t0_, plan_}};
}

void Mission::spliced(double splice, FlownPlan plan) {
  plan_ = std::move(plan);
  t0_ = splice;
  flown_.emplace_back(t0_, plan_);
}

GraspOutcome Mission::planningFailed(const std::string& why) {
  GraspOutcome o;
  o.grasp = index_ + 1;
  o.grasps = grasps_.size();
  o.place = current().place;
  o.message = "grasp " + std::to_string(o.grasp) + "/" + std::to_string(o.grasps) + (o.place ? " [place]" : " [pick]") +
              ": FAILED: planning failed: " + why;
  failed_ = true;
  all_ok_ = false;
  return o;
}

GraspOutcome Mission::finish(const ReplanStats* replans) {
  const qgp::ScenarioGrasp& g = current();
  GraspOutcome o;
  o.grasp = index_ + 1;
  o.grasps = grasps_.size();
  o.place = g.place;
  const double maneuver_start = flown_.empty() ? t0_ : flown_.front().first;
  const double t_g = t0_ + plan_.grasp_time, t_end = t_g + plan_.grasp_duration, t_done = t0_ + plan_.duration;
  o.total_time = t_done - maneuver_start;
  o.planning_time = flown_.empty() ? plan_.planning_time : flown_.front().second.planning_time;
  if (replans) {
    o.replans = replans->spliced;
    o.replans_dropped = replans->dropped;
    o.replans_failed = replans->failed;
    o.replan_rate = replans->rate();
    std::vector<double> times = replans->planning_times;
    if (!times.empty()) {
      std::sort(times.begin(), times.end());
      o.replan_time_median = times[times.size() / 2];
      o.replan_time_max = times.back();
    }
    o.meeting_shift = replans->meeting_shift;
  }
  std::vector<TimedPoint> body, gripper, target, shifts;
  flownPaths(&body, &gripper);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    target = target_truth_;
    shifts = shifts_;
  }
  // A pick is measured against the target's ground truth; a place against where it was to put the target
  // (the held target moves with the gripper), and so is a pick without ground truth in the closure window
  // (the planned target path: the carrier agrees).
  if (g.place || std::none_of(target.begin(), target.end(), [&](const TimedPoint& p) { return p.t >= t_g && p.t <= t_end; })) {
    target.clear();
    for (const TimedPoint& p : plan_.target) target.push_back({t0_ + p.t, p.value});
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    o.holding = holding_;
    // Each command holds until the next one.
    for (size_t k = 0; k + 1 < rotor_at_limit_.size(); ++k) {
      const auto& [t, at_limit] = rotor_at_limit_[k];
      if (at_limit && t >= maneuver_start && t <= t_done) o.saturated_time += rotor_at_limit_[k + 1].first - t;
    }
    // To the microsecond: a sum of differences of stamps carries rounding (five 2 ms commands at a limit
    // summed to 0.010000000000000009 s, beyond a 10 ms bound they are within).
    o.saturated_time = std::round(o.saturated_time * 1e6) / 1e6;
  }
  // The reference flown: each plan from its start until the next one's.
  std::vector<Eigen::Vector3d> flown, reference;
  for (const TimedPoint& p : body) {
    if (p.t < maneuver_start || p.t > t_done) continue;
    size_t k = 0;
    while (k + 1 < flown_.size() && flown_[k + 1].first <= p.t) ++k;
    const auto& [start, plan] = flown_.empty() ? std::pair<double, FlownPlan>{t0_, plan_} : flown_[k];
    flown.push_back(p.value);
    reference.push_back(plan.body.at(p.t - start).position + shiftAt(shifts, p.t));
  }
  o.max_closure_error = maxErrorInWindow(gripper, target, t_g, t_end);
  o.rms_tracking_error = rmsError(flown, reference);
  // The hover error 0.1 s before the measuring instant, not at the last sample received: ground truth still in
  // flight at that instant made two lockstep runs of one seed differ by a sample (0.6 um).
  const auto settled = std::find_if(body.rbegin(), body.rend(), [&](const TimedPoint& p) { return p.t <= measureAt() - 0.1; });
  const TimedPoint* hover = settled != body.rend() ? &*settled : body.empty() ? nullptr : &body.back();
  o.final_hover_error = hover == nullptr ? 0.0 : (hover->value - g.request.final.position).norm();
  // No data is no measurement: a grasp whose figures could not be computed has failed, and says why.
  std::string missing;
  if (o.max_closure_error < 0.0) missing = "no ground truth during the closure";
  if (flown.empty()) missing = "no ground truth during the maneuver";
  if (body.empty() || body.back().t < t_done) missing = "no ground truth after the maneuver";
  o.success = missing.empty() && (g.place ? !o.holding : o.holding);
  char line[512];
  if (missing.empty()) {
    std::snprintf(line, sizeof(line),
                  "grasp %zu/%zu [%s]: %s (%s), max closure error %.1f mm, RMS tracking %.1f mm, final hover error "
                  "%.1f mm, rotors at a limit %.3f s, total %.3f s (t_g %.3f s, %s closure), planning %.1f ms",
                  o.grasp, o.grasps, g.place ? "place" : "pick", o.success ? "SUCCESS" : "FAILED",
                  o.holding ? "holding" : "not holding", 1e3 * o.max_closure_error, 1e3 * o.rms_tracking_error,
                  1e3 * o.final_hover_error, o.saturated_time, o.total_time, t_g - maneuver_start,
                  plan_.closure_class.c_str(), 1e3 * o.planning_time);
    if (replans) {
      char more[256];
      std::snprintf(more, sizeof(more),
                    ", %d re-plans at %.1f Hz (planner median %.1f ms, max %.1f ms; %d dropped, %d refused), meeting "
                    "point moved %.1f mm",
                    o.replans, o.replan_rate, 1e3 * o.replan_time_median, 1e3 * o.replan_time_max, o.replans_dropped,
                    o.replans_failed, 1e3 * o.meeting_shift);
      std::strncat(line, more, sizeof(line) - std::strlen(line) - 1);
    }
  } else {
    std::snprintf(line, sizeof(line), "grasp %zu/%zu [%s]: FAILED (%s), %s", o.grasp, o.grasps,
                  g.place ? "place" : "pick", o.holding ? "holding" : "not holding", missing.c_str());
  }
  o.message = line;
  all_ok_ = all_ok_ && o.success;
  ++index_;
  return o;
}

}  // namespace quad_bringup
