// Compound grasp optimisation (thesis Alg. 1, sections 6.4-6.7, ch. 7) and the sampled output.
//
// For a closure class and direction the objective is T_i(x) + T_g + T_f(x), where T_i and T_f are the
// minimum feasible transfer durations (Alg. 2, min_time_transfer.h) to and from the closure given by
// x = (zeta_g, xi_g, T_g[, xi_dot_g]). Infeasible points (closure rotor limits, no feasible transfer)
// get a graded penalty, and the derivative-free NLopt Sbplx minimises it. `global` first runs the
// local optimisation from the guess, then evaluates a seeded grid of closures for every class and
// direction and optimises locally from the best seeds of each; `local` runs one optimisation from the
// guess (the thesis' method); `fixed` only minimises T_i, T_f. Every phase stops at the time budget.
#include "quad_grasp_planner/grasp_planner.h"
#include "quad_grasp_planner/shape_optimisation.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <future>
#include <limits>
#include <memory>
#include <nlopt.hpp>
#include <sstream>
#include <thread>

#include "closure_search.h"
#include "compound_problem.h"

namespace quad_grasp_planner {

using detail::Clock;
using detail::closureEnd;
using detail::closureStart;
using detail::ClosureSearch;
using detail::CompoundProblem;
using detail::elapsed;
using detail::Evaluation;

namespace {

// Runs task(0) .. task(n - 1) on up to `threads` threads (this one among them), each task once.
template <typename Task>
void runTasks(int n, int threads, const Task& task) {
  std::atomic<int> next{0};
  const auto worker = [&] {
    for (int i = next++; i < n; i = next++) task(i);
  };
  std::vector<std::future<void>> helpers;
  for (int t = 1; t < std::min(threads, n); ++t) helpers.push_back(std::async(std::launch::async, worker));
  worker();
  for (auto& h : helpers) h.get();
}

void addTrajectorySamples(const VehicleParams& vehicle, PlanResult* r) {
  const double total = r->totalDuration();
  const int n = static_cast<int>(std::floor(total / r->sample_period + 1e-9));
  r->samples.clear();
  r->samples.reserve(n + 2);
  for (int i = 0; i <= n; ++i) r->samples.push_back(r->evaluate(vehicle, i * r->sample_period));
  if (total - n * r->sample_period > 1e-9) r->samples.push_back(r->evaluate(vehicle, total));
}

// "" when the body origin and the gripper centre stay at least min_height above the floor (z = 0)
// at every sample; else where the lowest of them goes.
std::string floorProblem(const PlanResult& r, double min_height);

// Samples the plan (addTrajectorySamples); false, with `refusal` and where in its message and no samples,
// when a sample goes below min_height.
bool sampleAboveTheFloor(const VehicleParams& vehicle, double min_height, const std::string& refusal,
                         Clock::time_point start, PlanResult* r) {
  addTrajectorySamples(vehicle, r);
  for (const TrajectorySample& s : r->samples) {
    r->max_tilt = std::max(r->max_tilt, std::acos(std::clamp(s.state.R_W_B(2, 2), -1.0, 1.0)));
  }
  const std::string floor = floorProblem(*r, min_height);
  if (floor.empty()) return true;
  r->message = refusal + floor;
  r->below_floor = true;
  r->samples.clear();
  r->planning_time = elapsed(start);
  return false;
}

// Which budget stopped a search.
std::string budgetSpent(const PlannerOptions& options, int evaluations) {
  std::ostringstream s;
  if (options.max_evaluations > 0 && evaluations >= options.max_evaluations) {
    s << options.max_evaluations << "-evaluation planning budget";
  } else {
    s << options.time_budget << " s planning budget";
  }
  return s.str();
}

// What a plan's message says of a transfer whose yaw winding is not the nearest turn's.
constexpr const char* kOtherWinding = "took another winding of the yaw (a turn more or less than the nearest)";

double lowestPoint(const VehicleParams& v, const TransferTrajectory& t, double dt) {
  double z = std::numeric_limits<double>::infinity();
  const Eigen::Vector3d r_g_b = v.gripperOffsetBody();
  for (double s = 0.0; s <= t.duration() + 1e-12; s += dt) {
    const FlatOutput f = t.evaluate(std::min(s, t.duration()));
    VehicleState state;
    if (flatToState(v, f, &state) != FlatMapStatus::kOk) {
      z = std::min(z, f.position.z());
      continue;
    }
    const Eigen::Vector3d body = bodyOriginOutput(v, f, state).position;  // a loaded leg's flat output is its CoM
    z = std::min({z, body.z(), (body + state.R_W_B * r_g_b).z()});
  }
  return z;
}

std::string floorProblem(const PlanResult& r, double min_height) {
  const TrajectorySample* lowest = nullptr;
  double z = std::numeric_limits<double>::infinity();
  bool gripper = false;
  for (const TrajectorySample& s : r.samples) {
    for (const auto& [height, is_gripper] : {std::pair<double, bool>{s.flat.position.z(), false}, {s.gripper_position.z(), true}}) {
      if (height < z) {
        z = height;
        lowest = &s;
        gripper = is_gripper;
      }
    }
  }
  if (!lowest || z >= min_height) return "";
  std::ostringstream s;
  s << "it takes the " << (gripper ? "gripper" : "body") << " to z = " << z << " m at t = " << lowest->time
    << " s, below the floor clearance min_height = " << min_height << " m";
  return s.str();
}

}  // namespace


const char* toString(PlanMode mode) {
  switch (mode) {
    case PlanMode::kGlobal: return "global";
    case PlanMode::kLocal: return "local";
    case PlanMode::kFixed: return "fixed";
    case PlanMode::kTransfer: return "transfer";
  }
  return "unknown";
}

const char* toString(ClassChoice choice) {
  switch (choice) {
    case ClassChoice::kAuto: return "auto";
    case ClassChoice::kHorizontal: return "horizontal";
    case ClassChoice::kVertical: return "vertical";
  }
  return "unknown";
}

bool parseClassChoice(const std::string& name, ClassChoice* out) {
  if (name.empty() || name == "auto") {
    *out = ClassChoice::kAuto;
  } else if (name == "horizontal") {
    *out = ClassChoice::kHorizontal;
  } else if (name == "vertical") {
    *out = ClassChoice::kVertical;
  } else {
    return false;
  }
  return true;
}

const char* toString(StopReason reason) {
  switch (reason) {
    case StopReason::kDone: return "done";
    case StopReason::kConverged: return "converged";
    case StopReason::kEvaluationLimit: return "evaluation limit";
    case StopReason::kTimeBudget: return "time budget";
    case StopReason::kRoundoff: return "roundoff limited";
    case StopReason::kOptimiserError: return "optimiser error";
  }
  return "unknown";
}

const char* toString(Meeting meeting) { return meeting == Meeting::kFree ? "free" : "fixed"; }

bool parseMeeting(const std::string& name, Meeting* out) {
  if (name.empty() || name == "fixed") {
    *out = Meeting::kFixed;
  } else if (name == "free") {
    *out = Meeting::kFree;
  } else {
    return false;
  }
  return true;
}

bool parsePlanMode(const std::string& name, PlanMode* out) {
  if (name.empty() || name == "global") {
    *out = PlanMode::kGlobal;
  } else if (name == "local") {
    *out = PlanMode::kLocal;
  } else if (name == "fixed") {
    *out = PlanMode::kFixed;
  } else if (name == "transfer") {
    *out = PlanMode::kTransfer;
  } else {
    return false;
  }
  return true;
}

TrajectorySample PlanResult::evaluate(const VehicleParams& vehicle, double t) const {
  TrajectorySample s;
  t = std::clamp(t, 0.0, totalDuration());
  s.time = t;
  const double t_g = approach_duration, t_f = approach_duration + grasp_duration;
  const VehicleParams flown = vehicle.withPayload(
      t < t_g ? approach_payload_mass
              : t <= t_f && grasp_duration > 0.0 ? closurePayloadMass(approach_payload_mass, depart_payload_mass)
                                                 : depart_payload_mass);
  if (t < t_g) {
    s.phase = Phase::kApproach;
    s.flat = approach.evaluate(t);
  } else if (t <= t_f && grasp_duration > 0.0) {
    s.phase = Phase::kGrasp;
    s.flat = closure_trajectory.evaluate(t - t_g);
  } else {
    s.phase = Phase::kDepart;
    s.flat = depart.evaluate(t - t_f);
  }
  flatToState(flown, s.flat, &s.state);
  // A transfer flown holding a payload is planned for the centre of mass (legBoundary): the sample gives
  // O_B's position and velocity, with the centre of mass' acceleration, jerk and snap, whose flat map the
  // state is. The closures are planned at O_B.
  if (s.phase != Phase::kGrasp) s.flat = bodyOriginOutput(flown, s.flat, s.state);
  s.state.position = s.flat.position;
  s.state.velocity = s.flat.velocity;
  s.gripper_position = s.state.position + s.state.R_W_B * vehicle.gripperOffsetBody();
  // A transfer alone plans no target: it is where the gripper is while held, else where the request put it.
  if (grasp_duration > 0.0) {
    s.target_position = closure_trajectory.targetPosition(t - t_g);
  } else {
    s.target_position = depart_payload_mass > 0.0 ? s.gripper_position : meeting_point;
  }
  return s;
}

GraspPlanner::GraspPlanner(const VehicleParams& vehicle, const PlannerOptions& options)
    : limits_(vehicle), vehicle_(vehicle), options_(options) {
  vehicle_.min_rotor_force += std::max(0.0, options.rotor_force_margin);
  vehicle_.max_rotor_force -= std::max(0.0, options.rotor_force_margin);
  // The searches and the dense check keep the plan's tilt limit, and the floor clearance when asked to
  // (floor_in_search); the thesis reference neither.
  options_.transfer.max_tilt = tiltLimit();
  // The searches plan transfers of the asked continuity (C^4: shape.continuity, unless search_c3_transfers);
  // the reference the thesis'.
  options_.transfer.continuity = options.thesis_reference || options.search_c3_transfers
                                     ? TransferTrajectory::Continuity::kC3
                                     : options.shape.continuity;
  options_.transfer.min_height =
      options.thesis_reference || !options.floor_in_search ? -std::numeric_limits<double>::infinity() : options.min_height;
}

double GraspPlanner::tiltLimit() const {
  const double limit = options_.max_tilt;
  return options_.thesis_reference || !(limit > 0.0 && limit < kNoTiltLimit) ? kNoTiltLimit : limit;
}

std::string GraspPlanner::planningLimits() const {
  if (!(options_.rotor_force_margin > 0.0)) return "";
  std::ostringstream s;
  s << " (rotor limits of the plan: [" << vehicle_.min_rotor_force << ", " << vehicle_.max_rotor_force
    << "] N, the vehicle's [" << limits_.min_rotor_force << ", " << limits_.max_rotor_force << "] N less the "
    << options_.rotor_force_margin << " N planning margin)";
  return s.str();
}

double GraspPlanner::marginFor(const PlanRequest& req) const {
  double margin = std::max(0.0, options_.rotor_force_margin);
  if (margin == 0.0) return 0.0;
  const auto leave = [&](const VehicleParams& v, const FlatOutput& flat) {
    VehicleState state;
    if (flatToState(v, flat, &state) != FlatMapStatus::kOk) return;
    margin = std::min(margin, std::min(state.rotor_forces.minCoeff() - limits_.min_rotor_force,
                                       limits_.max_rotor_force - state.rotor_forces.maxCoeff()));
  };
  const VehicleParams approach =
      limits_.withPayload(req.mode == PlanMode::kTransfer ? req.depart_payload_mass : req.approach_payload_mass);
  leave(approach, req.initial.toFlatOutput());
  leave(limits_.withPayload(req.depart_payload_mass), req.final.toFlatOutput());
  if (req.mode == PlanMode::kFixed) {
    ClosureTrajectory closure;
    const VehicleParams closing = limits_.withPayload(closurePayloadMass(req.approach_payload_mass, req.depart_payload_mass));
    if (closure.create(closing, req.guess, req.target_position, req.target_velocity).empty()) {
      double lo = 0.0, hi = 0.0;
      closure.rotorForceRange(&lo, &hi);
      margin = std::min(margin, std::min(lo - limits_.min_rotor_force, limits_.max_rotor_force - hi));
    }
  }
  // A boundary exactly on the planning limits would leave the transfer from it no room to move (its
  // forces must change right away): where the band is needed, half of what the boundaries leave.
  if (margin < options_.rotor_force_margin) margin *= 0.5;
  return std::max(0.0, margin);
}

namespace {

// A transfer no duration of the thesis' space makes feasible (its least violation settled: fixed mode and
// MODE_TRANSFER), restored by the shape optimisation (SLSQP: a local search, whose answer depends on where
// it starts): from the search's least-violating duration and from its golden-section refinement
// (leastViolatingTransfer), the shorter restoration. *found becomes the restored transfer; when neither
// restores one, the least-violating one, and its message says so.
void restoreInfeasible(const VehicleParams& v, const FlatBoundary& a, const FlatBoundary& b,
                       const PlannerOptions& options, MinTimeTransferResult* found) {
  const MinTimeTransferResult least = leastViolatingTransfer(v, a, b, options.transfer);
  const bool shaped = options.shape.extra_control_points > 0;
  ShapeResult best;
  if (shaped) {
    best = optimiseTransferShape(v, a, b, found->trajectory, options.shape, options.verify_dt);
    const double T = least.trajectory.duration();
    if (T > 0.0 && std::abs(T - found->trajectory.duration()) > 1e-3 * T) {
      const ShapeResult r = optimiseTransferShape(v, a, b, least.trajectory, options.shape, options.verify_dt);
      if (r.improved && (!best.improved || r.trajectory.duration() < best.trajectory.duration())) best = r;
    }
  }
  if (!best.improved) {
    // Only the figure: a duration the full scan finds feasible (an island the search's coarse scan missed)
    // has not been through the dense check's repair; the search's answer stands.
    if (least.trajectory.duration() > 0.0 && !least.feasible && least.violation < found->violation) *found = least;
    if (shaped) {
      found->message += " in the thesis' space, and the shape optimisation with " +
                        std::to_string(options.shape.extra_control_points) + " extra control points found none either";
    }
    return;
  }
  found->feasible = true;
  found->trajectory = best.trajectory;
  found->duration = best.trajectory.duration();
  found->violation = best.violation;
  found->message.clear();
}

// ShapeOptions::evaluation_threads for a transfer shaped while nothing else runs: every core, up to two.
int aloneThreads() { return std::thread::hardware_concurrency() >= 2 ? 2 : 1; }

// A re-plan's departure shaped from the flown one (PlanRequest::depart_guess: its interior points, moved
// with the closure's end, and its T_f): `t` := that departure when the guess fits the shaping's space and
// the answer passes the dense check; whether it did.
// `threads`: ShapeOptions::evaluation_threads, 2 where nothing else runs meanwhile.
bool departFromGuess(const VehicleParams& v, const FlatBoundary& grasp_end, const FlatBoundary& final_state,
                     const PlanRequest& req, const PlannerOptions& options, MinTimeTransferResult* t, int threads) {
  const TransferShape& guess = req.depart_guess;
  // Turning as far as the flown one did (the thesis' space may have taken another winding here, and the
  // closure's yaw may be a turn off the flown one's): a turn more or less would make the shape from the
  // guess wind a full turn on its way.
  FlatBoundary end = final_state;
  const double turned = grasp_end.yaw + (guess.end_yaw - guess.start_yaw);
  end.yaw += 2.0 * M_PI * std::round((turned - final_state.yaw) / (2.0 * M_PI));
  TransferTrajectory warm;
  if (options.shape.extra_control_points <= 0 || guess.empty() ||
      guess.interior.rows() != options.shape.extra_control_points ||
      guess.interior_yaw.rows() != options.shape.extra_yaw_points || guess.continuity != options.shape.continuity ||
      !warm.create(grasp_end, end, guess)) {
    return false;
  }
  ShapeOptions shape = options.shape;
  shape.evaluation_threads = threads;
  const ShapeResult shaped = optimiseTransferShape(v, grasp_end, end, warm, shape, options.verify_dt);
  if (!(shaped.violation <= 0.0) || !(shaped.trajectory.duration() > 0.0)) return false;
  t->feasible = true;
  t->trajectory = shaped.trajectory;
  t->duration = shaped.trajectory.duration();
  t->violation = shaped.violation;
  t->message.clear();
  return true;
}

// Returns whether the departure now is the one shaped from the request's guess.
bool restoreTransfers(const PlannerOptions& options_, const VehicleParams& approach_vehicle,
                      const VehicleParams& depart_vehicle, const PlanRequest& req, Evaluation* e) {
  // A closure whose own forces are within the limits, with a transfer the thesis' space cannot fly at
  // any duration (section 6.6): the extra control points may make one feasible; without them, the message
  // gives the least violation.
  if (e->feasible || e->closure.duration() <= 0.0) return false;
  double f_min = 0.0, f_max = 0.0;
  e->closure.rotorForceRange(&f_min, &f_max);
  if (f_max > approach_vehicle.max_rotor_force || f_min < approach_vehicle.min_rotor_force) return false;
  const FlatBoundary grasp_start = closureStart(approach_vehicle, e->closure);
  const FlatBoundary grasp_end = closureEnd(depart_vehicle, e->closure, e->params.duration);
  FlatBoundary final_state = req.final;
  final_state.yaw = e->final_yaw;  // the evaluation's winding
  bool restored = false;
  const auto restore = [&](const VehicleParams& v, const FlatBoundary& a, const FlatBoundary& b,
                           MinTimeTransferResult* t) {
    if (t->feasible || !(t->trajectory.duration() > 0.0)) return;  // or never searched: the closure failed
    restoreInfeasible(v, a, b, options_, t);
    restored = true;
  };
  if (req.meeting == Meeting::kFixed) restore(approach_vehicle, req.initial, grasp_start, &e->approach);  // free: it moves the meeting
  // A re-plan's departure from the flown one first: from a closure that moved, the thesis' space may have
  // none (or an island seconds longer), and a restoration from there costs hundreds of milliseconds.
  const bool from_guess = !e->depart.feasible && e->depart.trajectory.duration() > 0.0 &&
                          departFromGuess(depart_vehicle, grasp_end, final_state, req, options_, &e->depart,
                                          aloneThreads());
  restore(depart_vehicle, grasp_end, final_state, &e->depart);
  if (!e->approach.feasible || !e->depart.feasible) {
    if (!restored) return from_guess;
    // As CompoundProblem says it, with the least violation the restoration found.
    e->why = !e->approach.feasible ? (req.meeting == Meeting::kFixed ? "approach: " : "") + e->approach.message
                                   : "departure: " + e->depart.message;
    return from_guess;
  }
  e->feasible = true;
  e->why.clear();
  e->violation = 0.0;
  e->cost = e->approach.duration + e->params.duration + e->depart.duration;
  return from_guess;
}

}  // namespace

PlanResult GraspPlanner::plan(const PlanRequest& req) const {
  // The request's own budgets and transfer space, where it gives them, replace the planner's.
  PlannerOptions own = options_;
  bool overridden = false;
  if (std::isfinite(req.time_budget) && req.time_budget > 0.0 && req.time_budget < options_.time_budget) {
    own.time_budget = req.time_budget;
    // The transfers' shaping too (per transfer): a re-plan in real time that answers after its splice
    // instant is dropped, so a shorter shape found late is worth nothing.
    own.shape.time_budget = std::min(own.shape.time_budget, req.time_budget);
    overridden = true;
  }
  if (req.max_evaluations > 0 && (options_.max_evaluations <= 0 || req.max_evaluations < options_.max_evaluations)) {
    own.max_evaluations = req.max_evaluations;
    overridden = true;
  }
  if (req.extra_control_points != 0 && req.extra_control_points >= -1 &&
      req.extra_control_points <= TransferTrajectory::kMaxExtraControlPoints) {
    own.shape.extra_control_points = std::max(0, req.extra_control_points);
    if (req.extra_control_points < 0) {  // the thesis' transfers, islands too
      own.island_extra_points = 0;
      own.shape.continuity = TransferTrajectory::Continuity::kC3;
    }
    overridden = true;
  }
  if (req.max_tilt > 0.0 && req.max_tilt <= M_PI && req.max_tilt != options_.max_tilt) {
    own.max_tilt = req.max_tilt;
    own.shape.max_tilt = std::min(own.shape.max_tilt, req.max_tilt);
    overridden = true;
  }
  if (overridden) {
    PlanRequest r = req;
    r.time_budget = 0.0;
    r.max_evaluations = 0;
    r.extra_control_points = 0;
    r.max_tilt = 0.0;
    return GraspPlanner(limits_, own).plan(r);
  }
  // A tilt limit: kept when the plan without it keeps it, else searched for (PlannerOptions::max_tilt).
  const double tilt_limit = tiltLimit();
  if (tilt_limit < kNoTiltLimit && !options_.tilt_in_search) {
    PlannerOptions without = options_;
    without.max_tilt = kNoTiltLimit;
    PlanRequest r = req;
    if (r.max_tilt == options_.max_tilt) r.max_tilt = 0.0;  // this planner's limit, applied here (a bad one is refused)
    const Clock::time_point start = Clock::now();
    PlanResult first = GraspPlanner(limits_, without).plan(r);
    if (!first.success) return first;  // the limit would only make it harder
    first.max_tilt = std::max(first.max_tilt, std::max(maxTransferTilt(limits_, first.approach, options_.verify_dt),
                                                       maxTransferTilt(limits_, first.depart, options_.verify_dt)));
    if (first.max_tilt <= tilt_limit + 1e-9) return first;
    PlannerOptions with = options_;
    with.tilt_in_search = true;
    PlanResult again = GraspPlanner(limits_, with).plan(r);
    std::ostringstream s;
    s << "; searched again with the tilt limit " << tilt_limit << " rad in the transfer checks (without it the plan tilts "
      << first.max_tilt << " rad)";
    again.message += s.str();
    again.planning_time = elapsed(start);
    return again;
  }
  // Boundaries that need the margin's band: plan with what they leave, and say so.
  const double margin = std::max(0.0, options_.rotor_force_margin);
  const double relaxed = marginFor(req);
  if (relaxed < margin - 1e-9) {
    PlannerOptions options = options_;
    options.rotor_force_margin = relaxed;
    PlanResult r = GraspPlanner(limits_, options).plan(req);
    std::ostringstream s;
    s << "; planning margin " << relaxed << " N instead of " << margin
      << " N: the request's boundary states or closure need rotor forces within " << margin << " N of the vehicle's limits ["
      << limits_.min_rotor_force << ", " << limits_.max_rotor_force << "] N";
    r.message += s.str();
    return r;
  }
  const Clock::time_point start = Clock::now();
  PlanResult result;
  result.message = validate(req);
  if (!result.message.empty()) {
    result.planning_time = elapsed(start);
    return result;
  }
  // The request's states are O_B's; a leg flown holding a payload is planned for its centre of mass.
  PlanRequest leg = req;
  leg.initial = legBoundary(vehicle_.withPayload(req.mode == PlanMode::kTransfer ? req.depart_payload_mass
                                                                                 : req.approach_payload_mass),
                            req.initial);
  leg.final = legBoundary(vehicle_.withPayload(req.depart_payload_mass), req.final);
  PlanResult planned = req.mode == PlanMode::kTransfer ? planTransfer(leg, start)
                       : req.meeting == Meeting::kFree && req.mode == PlanMode::kGlobal ? planFreeGlobal(leg, start)
                                                                                         : search(leg, start);
  if (planned.below_floor && !options_.floor_in_search && !options_.thesis_reference) {
    // The best plan without the floor goes into it: search again with the floor in every check.
    PlannerOptions with_floor = options_;
    with_floor.floor_in_search = true;
    PlanResult again = GraspPlanner(limits_, with_floor).plan(req);
    again.message += "; searched again with the floor clearance in the transfer checks (without it, " +
                     planned.message + ")";
    planned = again;
  }
  if (!planned.success && !options_.thesis_reference && options_.shape.continuity == TransferTrajectory::Continuity::kC4) {
    // C^4 transfers must meet a closure's forces where it starts and ends: a closure that starts on a
    // limit leaves them no room. Rather than fail where the thesis' transfers plan, plan those.
    PlannerOptions c3 = options_;
    c3.shape.continuity = TransferTrajectory::Continuity::kC3;
    PlanResult r = GraspPlanner(limits_, c3).plan(req);
    r.message += "; with the thesis' C^3 transfers: no C^4 plan (" + planned.message + ")";
    planned = r;
  }
  planned.planning_time = elapsed(start);
  return planned;
}

PlanResult GraspPlanner::planTransfer(const PlanRequest& req, Clock::time_point start) const {
  PlanResult result;
  result.meeting = req.meeting;
  result.meeting_point = req.target_position;
  result.sample_period = req.sample_period > 0.0 ? req.sample_period : 0.01;
  result.approach_payload_mass = result.depart_payload_mass = req.depart_payload_mass;
  result.rotor_force_margin = std::max(0.0, options_.rotor_force_margin);
  const VehicleParams v = vehicle_.withPayload(req.depart_payload_mass);
  FlatBoundary end = req.final;
  end.yaw = unwrapNear(end.yaw, req.initial.yaw);
  // The warm start finds the island near a previous duration; the cold scan the first feasible one. The
  // shorter of the two.
  MinTimeTransferOptions transfer = options_.transfer;
  transfer.settle_least_violation = true;  // one transfer: its least violation goes into the message
  MinTimeTransferResult best = minTimeTransfer(v, req.initial, end, transfer);
  if (req.depart_duration_guess > 0.0) {
    const MinTimeTransferResult warm = minTimeTransfer(v, req.initial, end, transfer, req.depart_duration_guess);
    if (warm.feasible && (!best.feasible || warm.duration < best.duration)) best = warm;
  }
  // The yaw's winding: a turn more and a turn less too, kept when shorter or the only feasible one (the
  // section 6.6 circle's end back to its grasp point: no duration the nearest way, 1.76 s a turn more).
  std::string winding;
  const double nearest_yaw = end.yaw;
  for (const double turn : {2.0 * M_PI, -2.0 * M_PI}) {
    if (options_.thesis_reference) break;
    FlatBoundary wound = end;
    wound.yaw = nearest_yaw + turn;
    const MinTimeTransferResult other = minTimeTransfer(v, req.initial, wound, transfer);
    if (other.feasible && (!best.feasible || other.duration < best.duration - transfer.tolerance)) {
      best = other;
      end = wound;
      winding = ", " + std::string(kOtherWinding);
    }
  }
  if (best.feasible) best = repairTransfer(v, req.initial, end, transfer, best, options_.verify_dt);
  // The larger search space: extra control points shorten it, or make one feasible where no duration of
  // the thesis' space is (ShapeResult::improved covers both).
  if (options_.shape.extra_control_points > 0 && best.trajectory.duration() > 0.0) {
    if (!best.feasible) {
      restoreInfeasible(v, req.initial, end, options_, &best);
    } else {
      const ShapeResult shaped = optimiseTransferShape(v, req.initial, end, best.trajectory, options_.shape, options_.verify_dt);
      if (shaped.improved) {
        best.trajectory = shaped.trajectory;
        best.duration = shaped.trajectory.duration();
        best.violation = shaped.violation;
      }
    }
  }
  result.search_time = elapsed(start);
  if (!best.feasible) {
    result.message = "no feasible transfer: " + best.message + planningLimits();
    result.planning_time = elapsed(start);
    return result;
  }
  result.depart = best.trajectory;
  result.depart_duration = best.duration;
  result.max_violation = denseTransferViolation(v, best.trajectory, options_.verify_dt).value;
  result.grasp_start = result.grasp_end = result.evaluate(vehicle_, 0.0).flat;  // at O_B
  if (!sampleAboveTheFloor(vehicle_, options_.min_height, "no feasible transfer: ", start, &result)) return result;
  result.success = true;
  std::ostringstream s;
  s << "transfer plan: T = " << result.depart_duration << " s";
  if (options_.shape.extra_control_points > 0) s << " (" << options_.shape.extra_control_points << " extra control points)";
  if (result.depart.continuity() == TransferTrajectory::Continuity::kC4) s << " (C^4)";
  s << winding;
  result.message = s.str();
  result.planning_time = elapsed(start);
  return result;
}

PlanResult GraspPlanner::planFreeGlobal(const PlanRequest& req, Clock::time_point start) const {
  // The free meeting's objective has narrow feasible regions (a loaded departure, a vertical closure) that
  // its own seeds may miss. The fixed-meeting search explores closures cheaply: two of them, at the
  // target's position now and then where it will be at that plan's t_g, give a closure near the free
  // optimum, which a local free search refines (of the same quality as a free global search after it in
  // every case measured, in half the time). Without a fixed-meeting plan the free search explores alone.
  // With a budget in evaluations (lockstep, in process: plans that must not depend on the machine's load)
  // the seeding searches share it, a quarter each, under the whole wall budget as a backstop; a quarter of
  // the wall budget each would bind first on a loaded machine (each takes 0.1-0.25 s here).
  const bool counted = options_.max_evaluations > 0;
  PlannerOptions quarter = options_;
  quarter.time_budget = counted ? options_.time_budget : options_.time_budget / 4;
  if (counted) quarter.max_evaluations = std::max(1, options_.max_evaluations / 4);
  // The seeds give the free search a closure (and the second one its meeting from the first's t_g, the
  // thesis' approach duration, which is what a free meeting flies): their transfers are not shaped.
  quarter.shape.extra_control_points = 0;
  quarter.island_extra_points = 0;
  const GraspPlanner seeding(limits_, quarter);
  int seeding_evaluations = 0;
  PlanRequest fixed = req;
  fixed.meeting = Meeting::kFixed;
  PlanRequest seeded = req;
  const PlanResult now = seeding.search(fixed, Clock::now());
  seeding_evaluations += now.evaluations;
  if (now.success) {
    fixed.target_position = req.target_position + req.target_velocity * now.graspTime();
    const PlanResult then = seeding.search(fixed, Clock::now());
    seeding_evaluations += then.evaluations;
    seeded.guess = then.success ? then.closure : now.closure;
  }
  PlannerOptions rest = options_;
  // With an evaluation budget the wall budget is a backstop for each search, the free one included: a
  // loaded machine whose seeding searches used it all must not leave the free search 0 s (it then failed).
  rest.time_budget = counted ? options_.time_budget : std::max(0.0, options_.time_budget - elapsed(start));
  if (counted) rest.max_evaluations = std::max(quarter.max_evaluations, options_.max_evaluations - seeding_evaluations);
  if (now.success) seeded.mode = PlanMode::kLocal;  // else: the free search explores on its own
  PlanResult result = GraspPlanner(limits_, rest).search(seeded, Clock::now());
  result.planning_time = elapsed(start);
  return result;
}

PlanResult GraspPlanner::search(const PlanRequest& req, Clock::time_point start) const {
  PlanResult result;
  const double margin = std::max(0.0, options_.rotor_force_margin);
  const PlanMode mode = req.mode;
  bool island = false;       // the departure was an island, reshaped
  bool warm_depart = false;  // the departure shaped from req.depart_guess
  const double t_g_min = req.min_grasp_duration > 0.0 ? req.min_grasp_duration : vehicle_.min_grasp_duration;
  result.sample_period = req.sample_period > 0.0 ? req.sample_period : 0.01;
  result.approach_payload_mass = req.approach_payload_mass;
  result.depart_payload_mass = req.depart_payload_mass;
  const VehicleParams approach_vehicle = vehicle_.withPayload(req.approach_payload_mass);
  const VehicleParams depart_vehicle = vehicle_.withPayload(req.depart_payload_mass);
  const VehicleParams closure_vehicle =
      vehicle_.withPayload(closurePayloadMass(req.approach_payload_mass, req.depart_payload_mass));

  // Fixed mode evaluates one closure: the least violation of its infeasible transfers (which picks their
  // winding, starts a restoration and goes into the message) is settled by full checks. The searches keep
  // ranking infeasible closures by the cheaper, coarse-led one (MinTimeTransferOptions).
  PlannerOptions fixed_options = options_;
  fixed_options.transfer.settle_least_violation = true;
  CompoundProblem problem(approach_vehicle, closure_vehicle, depart_vehicle, mode == PlanMode::kFixed ? fixed_options : options_, req,
                          start);
  StopReason stop = StopReason::kDone;
  Evaluation chosen;
  if (mode == PlanMode::kFixed) {
    if (req.guess.duration < t_g_min - 1e-12) {
      std::ostringstream s;
      s << "guess.duration = " << req.guess.duration << " s is below the minimum grasp duration "
        << t_g_min << " s";
      result.message = s.str();
      result.planning_time = elapsed(start);
      return result;
    }
    chosen = problem.evaluate(req.guess, false);
    if (!chosen.feasible && chosen.closure.duration() <= 0.0) chosen.why = "guess: " + chosen.why;
    warm_depart = restoreTransfers(options_, approach_vehicle, depart_vehicle, req, &chosen);
  } else if (mode == PlanMode::kLocal) {
    ClosureSearch search(&problem, vehicle_, options_, req.guess.closure_class,
                         req.guess.direction >= 0 ? 1 : -1, t_g_min);
    ClosureParams from = req.guess;
    from.duration = std::max(from.duration, t_g_min);
    chosen = search.optimise(from, options_, &stop);
  } else {
    std::vector<std::pair<ClosureClass, int>> candidates;
    const bool any = req.closure_class == ClassChoice::kAuto;
    if (any || req.closure_class == ClassChoice::kHorizontal) {
      candidates.push_back({ClosureClass::kHorizontal, 1});
      candidates.push_back({ClosureClass::kHorizontal, -1});
    }
    if (any || req.closure_class == ClassChoice::kVertical) candidates.push_back({ClosureClass::kVertical, 1});
    // The exploration as independent tasks on threads of their own: each class/direction's seeding (after
    // the guess's local run in its class), then each local run from the best seeds, then the polish. Each
    // task evaluates on a problem of its own: a run starts its warm starts afresh from its seed, so every
    // task sees the evaluations it would see in turn with the others, and the plan is the same, bit for
    // bit, whatever the threads. A budget in evaluations caps each task (deterministic whatever their
    // timing) rather than their sum.
    const int k = static_cast<int>(candidates.size());
    const int runs = std::max(0, options_.global_local_runs);
    std::vector<std::unique_ptr<CompoundProblem>> problems;  // seeding per class, then runs, then polish
    const auto fresh = [&] {
      problems.push_back(std::make_unique<CompoundProblem>(approach_vehicle, closure_vehicle, depart_vehicle, options_, req, start));
      return problems.back().get();
    };
    std::vector<ClosureSearch> searches;  // per class, on its seeding problem
    for (const auto& [cls, direction] : candidates) searches.emplace_back(fresh(), vehicle_, options_, cls, direction, t_g_min);
    std::atomic<bool> budget_spent{false};  // by any task
    const auto noteStop = [&](StopReason s) {
      if (s == StopReason::kTimeBudget) budget_spent = true;
    };
    const int threads = std::max(1, options_.search_threads > 0 ? options_.search_threads
                                                                : static_cast<int>(std::thread::hardware_concurrency()));
    std::vector<std::vector<Evaluation>> seeded(candidates.size());
    runTasks(k, threads, [&](int c) {
      CompoundProblem& own = *problems[c];
      // The thesis' own method, one local run from the guess, comes first: global is never worse than
      // local for the same request, even when the budget stops the exploration.
      if (req.guess.duration > 0.0 && candidates[c].first == req.guess.closure_class &&
          (candidates[c].first != ClosureClass::kHorizontal || candidates[c].second == (req.guess.direction >= 0 ? 1 : -1))) {
        ClosureParams from = req.guess;
        from.duration = std::max(from.duration, t_g_min);
        StopReason s = StopReason::kDone;
        searches[c].optimise(from, options_, &s);
        noteStop(s);
      }
      // Seed closures spread over the class' parameters; the seeds chain warm starts (neighbouring
      // closures have similar transfer durations).
      own.resetWarmStart();
      for (const ClosureParams& p : searches[c].seeds(vehicle_, t_g_min)) {
        if (own.outOfTime()) {
          noteStop(StopReason::kTimeBudget);
          break;
        }
        seeded[c].push_back(own.evaluate(p, options_.warm_start_seeds));
      }
      std::sort(seeded[c].begin(), seeded[c].end(),
                [](const Evaluation& a, const Evaluation& b) { return a.penalised < b.penalised; });
    });
    // Explore: a local run from the best seeds of every class/direction.
    std::vector<ClosureSearch> run_searches;
    std::vector<std::pair<int, int>> run_of;  // (class, seed)
    for (int c = 0; c < k; ++c) {
      for (int run = 0; run < runs && run < static_cast<int>(seeded[c].size()); ++run) {
        run_searches.emplace_back(fresh(), vehicle_, options_, candidates[c].first, candidates[c].second, t_g_min);
        run_of.push_back({c, run});
      }
    }
    runTasks(static_cast<int>(run_of.size()), threads, [&](int r) {
      const auto [c, run] = run_of[r];
      if (run_searches[r].problem().outOfTime()) return;
      StopReason s = StopReason::kDone;
      run_searches[r].optimise(seeded[c][run].params, options_, &s, options_.explore_algorithm, &seeded[c][run]);
      noteStop(s);
    });
    for (const auto& own : problems) problem.absorb(*own);
    // Polish the best closure found with the robust simplex (Sbplx).
    if (options_.polish && problem.best().feasible && !problem.outOfTime()) {
      const Evaluation best = problem.best();
      const ClosureParams& b = best.params;
      for (size_t c = 0; c < candidates.size(); ++c) {
        if (candidates[c].first != b.closure_class ||
            (b.closure_class == ClosureClass::kHorizontal && candidates[c].second != b.direction)) {
          continue;
        }
        CompoundProblem* polish = fresh();
        ClosureSearch search(polish, vehicle_, options_, candidates[c].first, candidates[c].second, t_g_min);
        StopReason s = StopReason::kDone;
        search.optimise(b, options_, &s, nlopt::LN_SBPLX, &best);
        noteStop(s);
        problem.absorb(*polish);
      }
    }
    if (budget_spent) stop = StopReason::kTimeBudget;
    chosen = problem.best();
    if (!chosen.feasible && chosen.why.empty()) chosen.why = problem.lastFailure();
  }
  if (!chosen.feasible) {
    const Evaluation& best = problem.best();
    if (best.feasible) chosen = best;  // a local run may end on a worse point than one it visited
  } else if (problem.best().feasible && problem.best().cost < chosen.cost) {
    chosen = problem.best();
  }
  result.evaluations = problem.evaluations();
  result.progress = problem.progress();
  result.search_time = elapsed(start);
  if (!chosen.feasible) {
    std::ostringstream s;
    s << "no feasible " << toString(mode) << " plan";
    if (mode == PlanMode::kFixed) s << " for the given closure";
    const std::string why = chosen.why.empty() ? problem.lastFailure() : chosen.why;
    s << ": " << (why.empty() ? "no closure evaluated" : why);
    if (stop == StopReason::kTimeBudget) s << " (stopped by the " << budgetSpent(options_, problem.evaluations()) << ")";
    s << planningLimits();
    result.message = s.str();
    result.planning_time = elapsed(start);
    return result;
  }

  // Guarantee the limits at the dense check's resolution (see repairTransfer), the tilt limit with them,
  // then publish.
  const double tilt_limit = options_.transfer.max_tilt;
  bool approach_wound = false, depart_wound = false;  // which transfers took another yaw winding
  double nearest_depart_yaw = 0.0;                     // the departure's end yaw the nearest turn gives
  {
    // The yaw's winding (psi + 2 pi k): the search took each transfer's nearest turn (in fixed mode, the
    // less violating of three where it could fly none). For the chosen closure, a turn more and a turn
    // less are tried too, and kept when shorter (the approach's only with a fixed meeting: a free one's
    // duration moves the meeting point).
    const auto shortened = [&](bool* wound) {  // the anytime profile ends on the shorter plan
      result.search_time = elapsed(start);  // the winding's search is part of the search
      result.progress.push_back({result.search_time, chosen.approach.duration + chosen.params.duration + chosen.depart.duration});
      *wound = true;
    };
    const double approach_yaw = chosen.closure.evaluate(0.0).yaw;
    for (const double turn : {2.0 * M_PI, -2.0 * M_PI}) {
      if (options_.thesis_reference || req.meeting != Meeting::kFixed) break;
      ClosureTrajectory wound = chosen.closure;
      wound.setYawReference(approach_yaw + turn);
      const MinTimeTransferResult other = minTimeTransfer(approach_vehicle, req.initial,
                                                          closureStart(approach_vehicle, wound),
                                                          options_.transfer, chosen.approach.duration);
      if (other.feasible && other.duration < chosen.approach.duration - options_.transfer.tolerance) {
        // The closure and everything after it turn by 2 pi: the same departure, its yaw shifted.
        const FlatBoundary grasp_end = closureEnd(depart_vehicle, wound, chosen.params.duration);
        FlatBoundary end = req.final;
        end.yaw = chosen.final_yaw + (wound.evaluate(0.0).yaw - chosen.closure.evaluate(0.0).yaw);
        chosen.final_yaw = end.yaw;
        chosen.closure = wound;
        chosen.approach = other;
        chosen.depart.trajectory.create(grasp_end, end, chosen.depart.duration, options_.transfer.continuity);
        shortened(&approach_wound);
      }
    }
    FlatBoundary final_state = req.final;
    final_state.yaw = chosen.final_yaw;  // the search's winding
    const double depart_yaw = final_state.yaw;
    nearest_depart_yaw = depart_yaw;
    for (const double turn : {2.0 * M_PI, -2.0 * M_PI}) {
      if (options_.thesis_reference) break;
      FlatBoundary wound = final_state;
      wound.yaw = depart_yaw + turn;
      const MinTimeTransferResult other =
          minTimeTransfer(depart_vehicle, closureEnd(depart_vehicle, chosen.closure, chosen.params.duration),
                          wound, options_.transfer, chosen.depart.duration);
      if (other.feasible && other.duration < chosen.depart.duration - options_.transfer.tolerance) {
        final_state = wound;
        chosen.depart = other;
        shortened(&depart_wound);
      }
    }
    if (req.meeting == Meeting::kFree) {
      // The dense check may lengthen the approach, which moves the meeting point: solve the meeting
      // again with the check inside, from the search's answer.
      const detail::ApproachSearch search = [&](const FlatBoundary& grasp_start, double warm) {
        const MinTimeTransferResult found =
            minTimeTransfer(approach_vehicle, req.initial, grasp_start, options_.transfer, warm);
        return found.feasible ? repairTransfer(approach_vehicle, req.initial, grasp_start, options_.transfer, found,
                                               options_.verify_dt)
                              : found;
      };
      const detail::TransferCheck check = [&](const TransferTrajectory& t) {
        return denseTransferViolation(approach_vehicle, t, options_.verify_dt, options_.transfer).value;
      };
      const std::string why =
          detail::meetMovingTarget(approach_vehicle, req, chosen.approach.duration, search, check, &chosen.closure, &chosen.approach);
      if (!why.empty()) {
        result.message = "no feasible plan: the best closure's meeting fails the dense rotor-limit check: " + why;
        result.planning_time = elapsed(start);
        return result;
      }
      // The closure may have moved (by |v_T| times the meeting's tolerance): the departure found, from
      // where it now ends (its duration may be a narrow island: a new search could miss it), is checked
      // and repaired below like any other.
      // (with its shape: one shaped from the guess keeps its points)
      const TransferTrajectory found = chosen.depart.trajectory;
      chosen.depart.trajectory.create(closureEnd(depart_vehicle, chosen.closure, chosen.params.duration), final_state,
                                      chosen.depart.duration, found.interiorPoints(), found.interiorYaw(),
                                      found.spanWidths(), found.continuity());
    } else {
      chosen.approach = repairTransfer(approach_vehicle, req.initial, closureStart(approach_vehicle, chosen.closure),
                                       options_.transfer, chosen.approach, options_.verify_dt);
    }
    const FlatBoundary depart_start = closureEnd(depart_vehicle, chosen.closure, chosen.params.duration);
    // A re-plan whose moved closure breaks the departure found for it (an island of the thesis' space that
    // moved with it: 18 s where the flown one takes 2.3 s, and no duration up to 30 s passes) is shaped from
    // the flown departure at once, rather than after the repair has stepped through every longer duration.
    bool reshaped = false;
    if (req.meeting == Meeting::kFree && !req.depart_guess.empty() &&
        denseTransferViolation(depart_vehicle, chosen.depart.trajectory, options_.verify_dt, options_.transfer).value > 0.0) {
      reshaped = departFromGuess(depart_vehicle, depart_start, final_state, req, options_, &chosen.depart, aloneThreads());
      warm_depart = warm_depart || reshaped;
    }
    if (!reshaped) {
      chosen.depart = repairTransfer(depart_vehicle, depart_start, final_state, options_.transfer, chosen.depart,
                                     options_.verify_dt);
    }
    if (!chosen.approach.feasible || !chosen.depart.feasible) {
      result.message = "no feasible plan: the best closure's transfers fail the dense rotor-limit check";
      if (tilt_limit < kNoTiltLimit) result.message += " (tilt at most " + std::to_string(tilt_limit) + " rad)";
      result.planning_time = elapsed(start);
      return result;
    }
    // A departure island (section 6.6): from a closure that moved (a re-plan after the target turned), the
    // thesis' space may have no departure near the one flown, only one seconds longer whose shape wanders
    // (20-28 s, tens of metres below the floor, were found where the flown one took 3 s). Extra control
    // points reshape that one (island_extra_points), even when the planner's transfers are the thesis'.
    if (!options_.thesis_reference && options_.island_extra_points > 0 && options_.shape.extra_control_points <= 0) {
      const FlatBoundary grasp_end = closureEnd(depart_vehicle, chosen.closure, chosen.params.duration);
      const bool longer = req.depart_duration_guess > 0.0 &&
                          chosen.depart.duration > req.depart_duration_guess + options_.island_slack;
      if (longer || lowestPoint(depart_vehicle, chosen.depart.trajectory, result.sample_period) < options_.min_height) {
        ShapeOptions shape = options_.shape;
        shape.extra_control_points = options_.island_extra_points;
        const ShapeResult shaped = optimiseTransferShape(depart_vehicle, grasp_end, final_state, chosen.depart.trajectory,
                                                         shape, options_.verify_dt);
        if (shaped.improved) {
          chosen.depart.trajectory = shaped.trajectory;
          chosen.depart.duration = shaped.trajectory.duration();
          chosen.depart.violation = shaped.violation;
          island = true;
        }
      }
    }
    // The larger search space (options.shape): extra control points placed by the optimiser shorten
    // each transfer between the same boundary states; the closure stays the one chosen above.
    if (options_.shape.extra_control_points > 0) {
      const auto reshape = [&](const VehicleParams& v, const FlatBoundary& a, const FlatBoundary& b,
                               MinTimeTransferResult* transfer, int threads) {
        ShapeOptions shape = options_.shape;
        shape.evaluation_threads = threads;
        const ShapeResult shaped = optimiseTransferShape(v, a, b, transfer->trajectory, shape, options_.verify_dt);
        if (!shaped.improved) return;
        transfer->trajectory = shaped.trajectory;
        transfer->duration = shaped.trajectory.duration();
        transfer->violation = shaped.violation;
      };
      // A shorter approach would move a free meeting's point: there only the departure is reshaped. The
      // two share nothing but the closure they end and start at: the approach is reshaped on a thread of
      // its own meanwhile (the result does not depend on it: the searches are budgeted in evaluations).
      std::future<void> approach;
      if (req.meeting == Meeting::kFixed && options_.shape_approach) {
        approach = std::async(std::launch::async, [&] {
          reshape(approach_vehicle, req.initial, closureStart(approach_vehicle, chosen.closure), &chosen.approach, 1);
        });
      }
      // From the flown departure (a re-plan's guess): kept at once when it stays within island_slack of
      // the flown one; longer (the closure moved far, and the shaping from the guess went astray), the
      // departure is shaped from the thesis' one as well and the shorter kept.
      const FlatBoundary grasp_end = closureEnd(depart_vehicle, chosen.closure, chosen.params.duration);
      const TransferShape& guess = req.depart_guess;
      const int departure_threads = approach.valid() ? 1 : aloneThreads();  // the approach's thread, or a second
      MinTimeTransferResult cold = chosen.depart;
      bool shape_cold = true;
      if (warm_depart) {  // already shaped from the guess, where the thesis' space had no departure
        shape_cold = chosen.depart.duration > guess.duration + options_.island_slack;
      } else {
        MinTimeTransferResult shaped;
        if (departFromGuess(depart_vehicle, grasp_end, final_state, req, options_, &shaped, departure_threads) &&
            shaped.duration < chosen.depart.duration) {
          chosen.depart.trajectory = shaped.trajectory;
          chosen.depart.duration = shaped.duration;
          chosen.depart.violation = shaped.violation;
          warm_depart = true;
          shape_cold = shaped.duration > guess.duration + options_.island_slack;
        }
      }
      if (shape_cold) {
        reshape(depart_vehicle, grasp_end, final_state, &cold, departure_threads);
        if (!warm_depart || cold.duration < chosen.depart.duration) {
          chosen.depart = cold;
          warm_depart = false;
        }
      }
      if (approach.valid()) approach.get();
    }
  }
  result.closure = chosen.params;
  result.rotor_force_margin = margin;
  result.closure.zeta = wrapToPi(result.closure.zeta);  // R_z is 2 pi periodic: report it in (-pi, pi]
  result.closure_trajectory = chosen.closure;
  result.approach = chosen.approach.trajectory;
  result.depart = chosen.depart.trajectory;
  result.approach_duration = chosen.approach.duration;
  result.grasp_duration = chosen.params.duration;
  result.depart_duration = chosen.depart.duration;
  result.meeting = req.meeting;
  result.meeting_point = chosen.closure.targetPosition(0.0);
  result.grasp_start = chosen.closure.evaluate(0.0);
  result.grasp_end = chosen.closure.evaluate(chosen.params.duration);
  // Dense check of the whole plan at verify_dt, independent of the search's sampling: the transfers'
  // is repairTransfer's, the closure's follows.
  result.max_violation = std::max(chosen.approach.violation, chosen.depart.violation);
  double closure_tilt = 0.0;
  for (double tau = 0.0; tau <= result.grasp_duration + 1e-12; tau += options_.verify_dt) {
    VehicleState state;
    if (flatToState(closure_vehicle, result.closure_trajectory.evaluate(tau), &state) != FlatMapStatus::kOk) {
      result.max_violation = std::max(result.max_violation, kSingularViolation);
      continue;
    }
    result.max_violation = std::max({result.max_violation, state.rotor_forces.maxCoeff() - vehicle_.max_rotor_force,
                                     vehicle_.min_rotor_force - state.rotor_forces.minCoeff()});
    closure_tilt = std::max(closure_tilt, std::acos(std::clamp(state.R_W_B(2, 2), -1.0, 1.0)));
  }
  result.max_tilt = closure_tilt;  // the transfers' follow from the samples (sampleAboveTheFloor)
  if (closure_tilt > tilt_limit + 1e-9) {
    std::ostringstream m;
    m << "no feasible plan: the best closure tilts " << closure_tilt << " rad, over the tilt limit " << tilt_limit
      << " rad (max_tilt)";
    result.message = m.str();
    result.planning_time = elapsed(start);
    return result;
  }
  // The search knows no floor: a plan into it is refused (a re-plan then keeps the flown one).
  if (!sampleAboveTheFloor(vehicle_, options_.min_height, "no feasible plan: the best one found ", start, &result)) {
    return result;
  }
  result.success = true;
  std::ostringstream s;
  s << toString(mode) << " plan: " << toString(chosen.params.closure_class) << " closure";
  if (chosen.params.closure_class == ClosureClass::kHorizontal) {
    s << " (direction " << (chosen.params.direction > 0 ? "+1" : "-1") << ")";
  }
  s << ", T_i = " << result.approach_duration << " s, T_g = " << result.grasp_duration
    << " s, T_f = " << result.depart_duration << " s, total " << result.totalDuration() << " s, ";
  if (req.meeting == Meeting::kFree) {
    s << "free meeting at t_g = " << result.approach_duration << " s at (" << result.meeting_point.x() << ", "
      << result.meeting_point.y() << ", " << result.meeting_point.z() << "), ";
  }
  s
    << result.evaluations << " evaluations (" << (stop == StopReason::kTimeBudget && options_.max_evaluations > 0 && result.evaluations >= options_.max_evaluations
            ? "evaluation budget"
            : toString(stop)) << "), largest tilt " << result.max_tilt << " rad";
  // A departure shaped from the flown one keeps the flown one's winding, whichever the thesis' space took.
  if (warm_depart) depart_wound = std::abs(result.depart.evaluate(result.depart_duration).yaw - nearest_depart_yaw) > M_PI;
  if (approach_wound || depart_wound) {
    s << "; " << (approach_wound ? "the approach" : "") << (approach_wound && depart_wound ? " and " : "")
      << (depart_wound ? "the departure" : "") << " " << kOtherWinding;
  }
  if (warm_depart) s << "; the departure shaped from the guess";
  if (island) s << "; the departure was an island of the thesis' space, reshaped with " << options_.island_extra_points << " extra control points";
  result.message = s.str();
  result.planning_time = elapsed(start);
  return result;
}

}  // namespace quad_grasp_planner
