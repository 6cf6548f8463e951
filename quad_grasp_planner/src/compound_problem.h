// The compound objective of a grasp (thesis Alg. 1, sections 6.4-6.7): for a closure x = (zeta_g, xi_g,
// T_g[, xi_dot_g]) of a class and direction, T_i(x) + T_g + T_f(x) with the minimum feasible transfer
// durations (Alg. 2, min_time_transfer.h) to and from it; infeasible points get a graded penalty.
// Internal to the planner library (grasp_planner.cpp, closure_search.h).
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "quad_grasp_planner/geometry.h"
#include "quad_grasp_planner/grasp_planner.h"

namespace quad_grasp_planner {
namespace detail {

using Clock = std::chrono::steady_clock;

constexpr double kPenaltyWeight = 10.0;     // [s/N] of violation
constexpr double kInfeasibleOffset = 10.0;  // [s] added to every infeasible point

inline double elapsed(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

// Where a closure's transfers meet it, in the flat output each leg is planned in (legBoundary: the centre
// of mass of a vehicle holding a payload): the approach ends at the closure's start, the departure starts
// at its end. The closure itself is planned at O_B.
inline FlatBoundary closureStart(const VehicleParams& approach_vehicle, const ClosureTrajectory& closure) {
  return legBoundary(approach_vehicle, FlatBoundary::fromFlatOutput(closure.evaluate(0.0)));
}
inline FlatBoundary closureEnd(const VehicleParams& depart_vehicle, const ClosureTrajectory& closure, double duration) {
  return legBoundary(depart_vehicle, FlatBoundary::fromFlatOutput(closure.evaluate(duration)));
}

// A minimum-time approach to a grasp-start state, warm-started at a duration (0: scan).
using ApproachSearch = std::function<MinTimeTransferResult(const FlatBoundary& grasp_start, double warm)>;
// The violation of a transfer at its duration [N] (<= 0: feasible), by the caller's check.
using TransferCheck = std::function<double(const TransferTrajectory&)>;

// Free meeting (Meeting::kFree): the grasp instant t_g at which the minimum-time approach to the closure
// around the target's position then, r_T(0) + v_T t_g, takes exactly t_g. Secant iteration on
// g(t) = T_i(t) - t from `warm` (or from the target's position at t = 0), with fixed-point steps where
// the secant misbehaves; a target the vehicle cannot catch has no root. On success the closure is moved
// to the meeting point of the approach's own duration, the approach rebuilt to its moved start (a shift
// of |v_T| times the search tolerance) and checked, stepping T up where the check fails. "" on success,
// else why not (*approach then holds the last attempt).
inline std::string meetMovingTarget(const VehicleParams& approach_vehicle, const PlanRequest& req, double warm,
                                    const ApproachSearch& search,
                                    const TransferCheck& check, ClosureTrajectory* closure,
                                    MinTimeTransferResult* approach) {
  constexpr int kMaxIterations = 30;
  const double tolerance = 5e-4;  // |g| [s]: the transfer search resolves T to 1e-4 s
  const auto moveTo = [&](double t) {
    closure->moveTarget(req.target_position + req.target_velocity * t);
    return closureStart(approach_vehicle, *closure);
  };
  const auto g = [&](double t, MinTimeTransferResult* r) {
    *r = search(moveTo(t), t);
    return r->feasible ? r->duration - t : std::numeric_limits<double>::quiet_NaN();
  };
  double t0 = std::max(0.0, warm);
  double g0 = g(t0, approach);
  const auto failed = [](double t, const std::string& why) {
    std::ostringstream s;
    s << "free meeting: to the target's position at t_g = " << t << " s: " << why;
    return s.str();
  };
  // No approach from the guess: from the target now, then from where it will be after 1, 2, 4, 8 s.
  for (double from : {0.0, 1.0, 2.0, 4.0, 8.0}) {
    if (!std::isnan(g0)) break;
    g0 = g(t0 = from, approach);
  }
  if (std::isnan(g0)) return failed(t0, approach->message);
  double t1 = t0 + g0, g1 = g0;  // a fixed-point step first
  bool converged = std::abs(g0) < tolerance;
  if (converged) t1 = t0;
  for (int k = 0; k < kMaxIterations && !converged; ++k) {
    MinTimeTransferResult r;
    g1 = g(t1, &r);
    if (std::isnan(g1)) return failed(t1, r.message);
    *approach = r;
    if (std::abs(g1) < tolerance) {
      converged = true;
      break;
    }
    double next = t1 + g1;  // fixed-point step
    if (std::abs(g1 - g0) > 1e-9) {
      const double secant = t1 - g1 * (t1 - t0) / (g1 - g0);
      if (std::isfinite(secant) && secant > 0.0 && std::abs(secant - t1) < 4.0 * std::abs(g1) + 1.0) next = secant;
    }
    t0 = t1;
    g0 = g1;
    t1 = std::max(0.0, next);
  }
  if (!converged) {
    std::ostringstream s;
    s << "free meeting: no grasp instant where the approach meets the target (moving at " << req.target_velocity.norm()
      << " m/s) after " << kMaxIterations << " iterations (last t_g " << t1 << " s, approach " << approach->duration
      << " s): the vehicle may not catch it";
    return s.str();
  }
  // Consistent by construction: the closure where the target is at the approach's own duration.
  for (int step = 0; step < 8; ++step) {
    const double T = approach->duration;
    const FlatBoundary grasp_start = moveTo(T);
    TransferTrajectory rebuilt;
    if (!rebuilt.create(req.initial, grasp_start, T, approach->trajectory.continuity())) return "free meeting: the approach cannot be rebuilt";
    const double violation = check(rebuilt);
    if (violation <= 0.0) {
      approach->trajectory = rebuilt;
      approach->violation = violation;
      return "";
    }
    approach->duration = T + 1e-4 * (1 << step);
  }
  return "free meeting: the approach to the meeting point fails the rotor-limit check";
}

// One evaluation of the compound objective.
struct Evaluation {
  bool feasible = false;
  double cost = std::numeric_limits<double>::infinity();       // T_i + T_g + T_f [s]
  double penalised = std::numeric_limits<double>::infinity();  // what the optimiser sees
  double violation = 0.0;                                      // [N]
  std::string why;
  ClosureParams params;
  ClosureTrajectory closure;
  MinTimeTransferResult approach;
  MinTimeTransferResult depart;
  double final_yaw = 0.0;  // the departure's end yaw: the request's, wound (the closure's yaw is its own)
};

class CompoundProblem {
 public:
  // approach_vehicle flies the approach, closure_vehicle the closure and depart_vehicle the departure
  // (each with the payload it holds then).
  CompoundProblem(const VehicleParams& approach_vehicle, const VehicleParams& closure_vehicle,
                  const VehicleParams& depart_vehicle, const PlannerOptions& options, const PlanRequest& request,
                  Clock::time_point start)
      : vehicle_(approach_vehicle),
        closure_vehicle_(closure_vehicle),
        depart_vehicle_(depart_vehicle),
        options_(options),
        request_(request),
        start_(start),
        hint_approach_(std::max(0.0, request.grasp_time_guess)),
        hint_depart_(std::max(0.0, request.depart_duration_guess)) {}

  // The wall-clock budget, or the budget in evaluations, is spent.
  bool outOfTime() const {
    return elapsed(start_) > options_.time_budget ||
           (options_.max_evaluations > 0 && evaluations_ >= options_.max_evaluations);
  }
  int evaluations() const { return evaluations_; }
  const Evaluation& best() const { return best_; }
  const std::vector<PlanResult::Improvement>& progress() const { return progress_; }
  const std::string& lastFailure() const { return last_failure_; }
  void noteFailure(const std::string& why) { last_failure_ = why; }

  // Evaluates a closure; warm = use the previous optimum of each transfer as a warm start.
  Evaluation evaluate(const ClosureParams& p, bool warm) {
    ++evaluations_;
    Evaluation e;
    e.params = p;
    const std::string why = e.closure.create(closure_vehicle_, p, request_.target_position, request_.target_velocity);
    if (!why.empty()) {
      e.why = why;
      e.penalised = 1e3 + penaltyForInadmissible(p);
      remember(e);
      return e;
    }
    double f_min = 0.0, f_max = 0.0;
    e.closure.rotorForceRange(&f_min, &f_max);
    // A warm-started request (a re-plan) starts from a closure its own search left on the planning
    // limits: within 1e-4 N of them it is not refused for round-off.
    const double closure_violation =
        std::max(f_max - vehicle_.max_rotor_force, vehicle_.min_rotor_force - f_min) -
        (hint_approach_ > 0.0 ? 1e-4 : 0.0);
    e.closure.setYawReference(request_.initial.yaw);
    std::string meeting_failure;
    if (request_.meeting == Meeting::kFree && closure_violation <= 0.0) {
      // The approach decides where the closure is: solve for the meeting first.
      const ApproachSearch search = [&](const FlatBoundary& grasp_start, double w) {
        return options_.thesis_reference ? thesisMinTimeTransfer(vehicle_, request_.initial, grasp_start, options_.transfer)
                                         : minTimeTransfer(vehicle_, request_.initial, grasp_start, options_.transfer, w);
      };
      const TransferCheck check = [&](const TransferTrajectory& t) {
        return transferViolation(vehicle_, t, options_.transfer).value;
      };
      const double from = warm && warm_approach_ > 0.0 ? warm_approach_ : hint_approach_;
      meeting_failure = meetMovingTarget(vehicle_, request_, from, search, check, &e.closure, &e.approach);
      if (!meeting_failure.empty()) e.approach.feasible = false;
    }
    // In fixed mode (the closure given, nothing searched), an approach that no duration makes feasible
    // with the nearest yaw turn may be with a turn more or less, and so may a departure (the yaw's winding;
    // the finalisation tries them for feasible ones too). Not in the searches: there they change which
    // infeasible closures look nearly feasible, and the global plans of the shipped scenarios came out
    // 0.1-1.9 s longer.
    const bool wind = !options_.thesis_reference && request_.mode == PlanMode::kFixed &&
                      request_.meeting == Meeting::kFixed && closure_violation <= 0.0;
    if (wind) {
      e.approach = minTimeTransfer(vehicle_, request_.initial, closureStart(vehicle_, e.closure),
                                   options_.transfer, warm ? warm_approach_ : hint_approach_);
      const ClosureTrajectory nearest = e.closure;
      for (const double turn : {2.0 * M_PI, -2.0 * M_PI}) {
        if (e.approach.feasible) break;
        ClosureTrajectory wound = nearest;
        wound.setYawReference(nearest.evaluate(0.0).yaw + turn);
        const MinTimeTransferResult other = minTimeTransfer(vehicle_, request_.initial,
                                                            closureStart(vehicle_, wound), options_.transfer);
        if (other.feasible || other.violation < e.approach.violation) {
          e.closure = wound;
          e.approach = other;
        }
      }
    }
    const FlatBoundary grasp_start = closureStart(vehicle_, e.closure);
    const FlatBoundary grasp_end = closureEnd(depart_vehicle_, e.closure, p.duration);
    FlatBoundary final_state = request_.final;
    final_state.yaw = unwrapNear(final_state.yaw, grasp_end.yaw);
    if (request_.meeting == Meeting::kFree) {
      if (closure_violation <= 0.0 && meeting_failure.empty()) {
        e.depart = options_.thesis_reference
                       ? thesisMinTimeTransfer(depart_vehicle_, grasp_end, final_state, options_.transfer)
                       : minTimeTransfer(depart_vehicle_, grasp_end, final_state, options_.transfer,
                                         warm ? warm_depart_ : hint_depart_);
      } else {
        e.approach.message = meeting_failure.empty() ? "not tried (the closure is infeasible)" : meeting_failure;
        if (e.approach.violation <= 0.0) e.approach.violation = closure_violation > 0.0 ? 0.0 : 1.0;
        e.depart.feasible = true;  // not tried: the approach decides
      }
    } else if (options_.thesis_reference) {
      e.approach = thesisMinTimeTransfer(vehicle_, request_.initial, grasp_start, options_.transfer);
      e.depart = thesisMinTimeTransfer(depart_vehicle_, grasp_end, final_state, options_.transfer);
    } else {
      if (!wind) {
        e.approach = minTimeTransfer(vehicle_, request_.initial, grasp_start, options_.transfer,
                                     warm ? warm_approach_ : hint_approach_);
      }
      e.depart = minTimeTransfer(depart_vehicle_, grasp_end, final_state, options_.transfer,
                                 warm ? warm_depart_ : hint_depart_);
    }
    // A departure that no duration makes feasible with the nearest turn: a turn more or less.
    const double nearest_final_yaw = final_state.yaw;
    for (const double turn : {2.0 * M_PI, -2.0 * M_PI}) {
      if (!wind || e.depart.feasible || !(e.depart.trajectory.duration() > 0.0)) break;
      FlatBoundary wound = final_state;
      wound.yaw = nearest_final_yaw + turn;
      const MinTimeTransferResult other = minTimeTransfer(depart_vehicle_, grasp_end, wound, options_.transfer);
      if (other.feasible || other.violation < e.depart.violation) {
        e.depart = other;
        final_state = wound;
      }
    }
    e.final_yaw = final_state.yaw;
    e.cost = e.approach.duration + p.duration + e.depart.duration;
    e.violation = std::max({closure_violation, e.approach.feasible ? 0.0 : e.approach.violation,
                            e.depart.feasible ? 0.0 : e.depart.violation});
    e.feasible = closure_violation <= 0.0 && e.approach.feasible && e.depart.feasible;
    if (e.feasible) {
      e.penalised = e.cost;
      warm_approach_ = e.approach.duration;
      warm_depart_ = e.depart.duration;
    } else {
      e.penalised = e.cost + kInfeasibleOffset + kPenaltyWeight * std::min(e.violation, 100.0);
      std::ostringstream s;
      if (closure_violation > 0.0) {
        s << "closure needs rotor forces in [" << f_min << ", " << f_max << "] N, outside [" << vehicle_.min_rotor_force
          << ", " << vehicle_.max_rotor_force << "] N";
        if (options_.rotor_force_margin > 0.0) {
          s << " (the vehicle's limits less the " << options_.rotor_force_margin << " N planning margin)";
        }
      } else if (!e.approach.feasible) {
        if (request_.meeting == Meeting::kFixed) s << "approach: ";
        s << e.approach.message;
      } else {
        s << "departure: " << e.depart.message;
      }
      e.why = s.str();
    }
    remember(e);
    return e;
  }

  void resetWarmStart() { warm_approach_ = warm_depart_ = 0.0; }
  // Takes in what another problem of the same request evaluated (a class/direction searched on its own):
  // its evaluations, its best where better, its improvements and its last failure.
  void absorb(const CompoundProblem& other) {
    evaluations_ += other.evaluations_;
    if (!other.last_failure_.empty()) last_failure_ = other.last_failure_;
    std::vector<PlanResult::Improvement> all = progress_;
    all.insert(all.end(), other.progress_.begin(), other.progress_.end());
    std::stable_sort(all.begin(), all.end(), [](const auto& a, const auto& b) { return a.time < b.time; });
    progress_.clear();
    for (const auto& i : all) {
      if (progress_.empty() || i.total < progress_.back().total) progress_.push_back(i);
    }
    if (other.best_.feasible && (!best_.feasible || other.best_.cost < best_.cost)) best_ = other.best_;
  }
  // Warm starts from an earlier evaluation's transfers (those it found).
  void warmStartFrom(const Evaluation& e) {
    warm_approach_ = e.approach.feasible ? e.approach.duration : 0.0;
    warm_depart_ = e.depart.feasible ? e.depart.duration : 0.0;
  }

 private:
  // A graded penalty for vertical closures whose thrust does not last T_g (so the optimiser can
  // walk back into the admissible set); other inadmissible points are flat.
  double penaltyForInadmissible(const ClosureParams& p) const {
    if (p.closure_class != ClosureClass::kVertical) return 0.0;
    const double lasting = ClosureTrajectory::verticalThrustDuration(vehicle_, p.xi, p.xi_rate, p.duration);
    return 100.0 * std::max(0.0, p.duration - lasting);
  }

  void remember(const Evaluation& e) {
    if (e.feasible && (!best_.feasible || e.cost < best_.cost)) {
      best_ = e;
      progress_.push_back({elapsed(start_), e.cost});
    }
    if (!e.feasible) last_failure_ = e.why;
  }

  const VehicleParams vehicle_;          // approach
  const VehicleParams closure_vehicle_;  // closure (closurePayloadMass)
  const VehicleParams depart_vehicle_;   // departure
  const PlannerOptions& options_;
  const PlanRequest& request_;
  Clock::time_point start_;
  int evaluations_ = 0;
  double warm_approach_ = 0.0;
  double warm_depart_ = 0.0;
  const double hint_approach_, hint_depart_;  // the request's warm starts, for a cold evaluation
  Evaluation best_;
  std::vector<PlanResult::Improvement> progress_;
  std::string last_failure_;

  friend class ClosureSearch;
};

// The optimisation variables of one class/direction and their bounds.
}  // namespace detail
}  // namespace quad_grasp_planner
