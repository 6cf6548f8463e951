// The compound objective of a grasp (thesis Alg. 1, sections 6.4-6.7): for a closure x = (zeta_g, xi_g,
// T_g[, xi_dot_g]) of a class and direction, T_i(x) + T_g + T_f(x) with the minimum feasible transfer
// durations (Alg. 2, min_time_transfer.h) to and from it; infeasible points get a graded penalty.
// Internal to the planner library (grasp_planner.cpp, closure_search.h).
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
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
};

class CompoundProblem {
 public:
  // approach_vehicle flies the approach and the closure, depart_vehicle the departure (each with the
  // payload it holds then).
  CompoundProblem(const VehicleParams& approach_vehicle, const VehicleParams& depart_vehicle,
                  const PlannerOptions& options, const PlanRequest& request, Clock::time_point start)
      : vehicle_(approach_vehicle),
        depart_vehicle_(depart_vehicle),
        options_(options),
        request_(request),
        start_(start) {}

  bool outOfTime() const { return elapsed(start_) > options_.time_budget; }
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
    const std::string why = e.closure.create(vehicle_, p, request_.target_position, request_.target_velocity);
    if (!why.empty()) {
      e.why = why;
      e.penalised = 1e3 + penaltyForInadmissible(p);
      remember(e);
      return e;
    }
    double f_min = 0.0, f_max = 0.0;
    e.closure.rotorForceRange(&f_min, &f_max);
    const double closure_violation =
        std::max(f_max - vehicle_.max_rotor_force, vehicle_.min_rotor_force - f_min);
    e.closure.setYawReference(request_.initial.yaw);
    const FlatBoundary grasp_start = FlatBoundary::fromFlatOutput(e.closure.evaluate(0.0));
    const FlatBoundary grasp_end = FlatBoundary::fromFlatOutput(e.closure.evaluate(p.duration));
    FlatBoundary final_state = request_.final;
    final_state.yaw = unwrapNear(final_state.yaw, grasp_end.yaw);
    if (options_.thesis_reference) {
      e.approach = thesisMinTimeTransfer(vehicle_, request_.initial, grasp_start, options_.transfer);
      e.depart = thesisMinTimeTransfer(depart_vehicle_, grasp_end, final_state, options_.transfer);
    } else {
      e.approach = minTimeTransfer(vehicle_, request_.initial, grasp_start, options_.transfer,
                                   warm ? warm_approach_ : 0.0);
      e.depart = minTimeTransfer(depart_vehicle_, grasp_end, final_state, options_.transfer,
                                 warm ? warm_depart_ : 0.0);
    }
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
        s << "approach: " << e.approach.message;
      } else {
        s << "departure: " << e.depart.message;
      }
      e.why = s.str();
    }
    remember(e);
    return e;
  }

  void resetWarmStart() { warm_approach_ = warm_depart_ = 0.0; }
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

  const VehicleParams vehicle_;         // approach and closure
  const VehicleParams depart_vehicle_;  // departure
  const PlannerOptions& options_;
  const PlanRequest& request_;
  Clock::time_point start_;
  int evaluations_ = 0;
  double warm_approach_ = 0.0;
  double warm_depart_ = 0.0;
  Evaluation best_;
  std::vector<PlanResult::Improvement> progress_;
  std::string last_failure_;

  friend class ClosureSearch;
};

// The optimisation variables of one class/direction and their bounds.
}  // namespace detail
}  // namespace quad_grasp_planner
