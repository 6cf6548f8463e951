#include "quad_bringup/mission_flight.h"

#include <algorithm>
#include <cstdio>

namespace quad_bringup {

namespace qgp = quad_grasp_planner;

namespace {

std::string format(const char* fmt, double a, double b, double c) {
  char buffer[256];
  std::snprintf(buffer, sizeof(buffer), fmt, a, b, c);
  return buffer;
}

}  // namespace

bool MissionFlight::fly(GraspOutcome* outcome) {
  const qgp::ScenarioGrasp& grasp = mission_.current();
  qgp::PlanRequest request = mission_.request();
  if (params_.mission.plan_evaluations > 0) request.max_evaluations = params_.mission.plan_evaluations;
  const bool free = request.meeting == qgp::Meeting::kFree && !grasp.place;
  // A maneuver start in sim time: plan plan_ahead before it.
  if (grasp.start_time > 0.0) {
    const double plan_at = grasp.start_time - params_.mission.plan_ahead;
    if (world_.now() > plan_at) {
      world_.warn(format("mission: start_time %.3f s is less than plan_ahead (%.3f s) ahead of now (t = %.3f s)",
                         grasp.start_time, params_.mission.plan_ahead, world_.now()));
    }
    if (!world_.waitUntil(plan_at, "the maneuver's start time")) return false;
  } else if (!world_.waitUntil(params_.mission.first_plan_at, "first_plan_at")) {
    return false;
  }
  double now = 0.0, start = 0.0;
  FlownPlan flown;
  for (int attempt = 1;; ++attempt) {
    now = world_.now();
    start = std::max(grasp.start_time, now + params_.mission.start_delay);
    if (free) {
      // The target where the estimate says it will be at the maneuver's start: never the scenario's numbers.
      if (!world_.waitFor([&] { return replanner_.estimate(world_.now()).has_value(); }, "a fresh /target/estimate")) {
        *outcome = mission_.planningFailed("no fresh target estimate (/target/estimate)");
        return true;
      }
      now = world_.now();
      start = std::max(grasp.start_time, now + params_.mission.start_delay);
      const TargetObservation target = *replanner_.estimate(now);
      request.target_position = target.at(start);
      request.target_velocity = target.velocity;
    }
    const std::string problem = world_.plan(request, &flown);
    if (!problem.empty()) {
      *outcome = mission_.planningFailed(problem);
      return true;
    }
    // A plan for a free meeting must arrive before its start (its meeting is timed from it).
    if (!free || world_.now() < start) break;
    if (attempt == 3) {
      *outcome = mission_.planningFailed("three plans in a row arrived after their start (start_delay too short?)");
      return true;
    }
    world_.warn(format("mission: the plan arrived at t = %.3f s, after its start %.3f s (planning %.0f ms): planning again",
                       world_.now(), start, 1e3 * flown.planning_time));
  }
  mission_.planned(now, flown, start);
  if (!grasp.place && !free) {
    // The thesis' meeting: the carrier places the target to meet the plan.
    world_.placeTarget(mission_.startTime() + flown.grasp_time, request.target_position, request.target_velocity);
  }
  world_.send(flown, mission_.startTime(), false, mission_.index());
  const bool replanning = free && params_.replan;
  if (replanning) replanner_.track(request, flown, mission_.startTime());
  // Sim instants compare with 1 ns of round-off, as the simulator's (a next instant 1e-16 s ahead of now
  // must not spin this loop at one instant).
  while (world_.now() < mission_.measureAt() - 1e-9) {
    if (replanner_.tracking()) replan();
    // The next check, or the next millisecond when the check is still due (a stale estimate): every
    // instant the mission holds is ahead of the last.
    double next = replanner_.tracking() ? std::min(replanner_.nextDue(), mission_.measureAt()) : mission_.measureAt();
    next = std::max(next, world_.now() + 1e-3);
    if (!world_.advance(std::min(next, mission_.measureAt()))) return false;
  }
  replanner_.stop();
  *outcome = mission_.finish(replanning ? &replanner_.stats() : nullptr);
  return true;
}

void MissionFlight::replan() {
  double splice = 0.0;
  std::optional<qgp::PlanRequest> request = replanner_.due(world_.now(), &splice);
  if (!request) return;
  FlownPlan flown;
  const std::string problem = replanner_.ask(
      *request, splice, [&](const qgp::PlanRequest& r, FlownPlan* plan) { return world_.plan(r, plan); }, &flown);
  if (!problem.empty()) {
    replanner_.refused();
    world_.warn("mission: re-plan for a splice at t = " + format("%.3f", splice, 0, 0) + " s refused (" + problem +
                "): flying the last good plan");
    return;
  }
  const std::string dropped = replanner_.answered(world_.now(), splice, flown);
  if (!dropped.empty()) {
    world_.warn("mission: re-plan dropped: " + dropped);
    return;
  }
  world_.send(flown, splice, true, mission_.index());
  mission_.spliced(splice, flown);
}

}  // namespace quad_bringup
