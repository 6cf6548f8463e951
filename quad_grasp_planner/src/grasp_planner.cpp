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

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <tuple>
#include <nlopt.hpp>
#include <sstream>

#include "quad_grasp_planner/geometry.h"

namespace quad_grasp_planner {
namespace {

using Clock = std::chrono::steady_clock;

constexpr double kMaxPosition = 1000.0;     // |r| limit on every position [m]
constexpr double kMaxVelocity = 30.0;       // [m/s]
constexpr double kMaxAcceleration = 50.0;   // [m/s^2]
constexpr double kMaxJerk = 500.0;          // [m/s^3]
constexpr double kMaxYawRate = 20.0;        // [rad/s]
constexpr double kMaxYaw = 1000.0;          // unwrapped yaw magnitude [rad]
constexpr double kPenaltyWeight = 10.0;     // [s/N] of violation
constexpr double kInfeasibleOffset = 10.0;  // [s] added to every infeasible point

double elapsed(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

std::string checkVector(const char* name, const Eigen::Vector3d& v, double limit, const char* unit) {
  std::ostringstream s;
  if (!v.allFinite()) {
    s << name << " is not finite (" << v.transpose() << ")";
  } else if (v.norm() > limit) {
    s << name << " has magnitude " << v.norm() << " " << unit << ", above the accepted " << limit << " "
      << unit;
  }
  return s.str();
}

std::string checkBoundary(const char* which, const FlatBoundary& b) {
  const std::string w(which);
  std::string why;
  if (!(why = checkVector((w + ".position").c_str(), b.position, kMaxPosition, "m")).empty()) return why;
  if (!(why = checkVector((w + ".velocity").c_str(), b.velocity, kMaxVelocity, "m/s")).empty()) return why;
  if (!(why = checkVector((w + ".acceleration").c_str(), b.acceleration, kMaxAcceleration, "m/s^2")).empty()) {
    return why;
  }
  if (!(why = checkVector((w + ".jerk").c_str(), b.jerk, kMaxJerk, "m/s^3")).empty()) return why;
  std::ostringstream s;
  if (!std::isfinite(b.yaw) || std::abs(b.yaw) > kMaxYaw) {
    s << w << ".yaw = " << b.yaw << " rad is not a usable yaw";
  } else if (!std::isfinite(b.yaw_rate) || std::abs(b.yaw_rate) > kMaxYawRate) {
    s << w << ".yaw_rate = " << b.yaw_rate << " rad/s is outside [-" << kMaxYawRate << ", "
      << kMaxYawRate << "]";
  }
  return s.str();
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
        s << "closure needs rotor forces in [" << f_min << ", " << f_max << "] N, outside ["
          << vehicle_.min_rotor_force << ", " << vehicle_.max_rotor_force << "] N";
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
class ClosureSearch {
 public:
  ClosureSearch(CompoundProblem* problem, const VehicleParams& vehicle, const PlannerOptions& options,
                ClosureClass cls, int direction, double min_grasp_duration)
      : problem_(problem), cls_(cls), direction_(direction) {
    double lo = 0.0, hi = 0.0;
    horizontalXiInterval(vehicle.gripper_zenith, &lo, &hi);
    const double t_max = std::max(options.max_grasp_duration, min_grasp_duration);
    if (cls == ClosureClass::kHorizontal) {
      lower_ = {-3.0 * M_PI, lo + 1e-3 * (hi - lo), min_grasp_duration};
      upper_ = {3.0 * M_PI, hi, t_max};
      step_ = {0.4, 0.2 * (hi - lo), 0.05};
    } else {
      lower_ = {-3.0 * M_PI, -M_PI_2, min_grasp_duration, -options.max_xi_rate};
      upper_ = {3.0 * M_PI, M_PI, t_max, options.max_xi_rate};
      step_ = {0.4, 0.2, 0.05, 0.4};
    }
  }

  int dimension() const { return static_cast<int>(lower_.size()); }

  ClosureParams toParams(const std::vector<double>& x) const {
    ClosureParams p;
    p.closure_class = cls_;
    p.direction = direction_;
    p.zeta = x[0];
    p.xi = x[1];
    p.duration = x[2];
    p.xi_rate = cls_ == ClosureClass::kVertical && x.size() > 3 ? x[3] : 0.0;
    return p;
  }

  std::vector<double> toVector(const ClosureParams& p) const {
    std::vector<double> x = {p.zeta, p.xi, p.duration};
    if (cls_ == ClosureClass::kVertical) x.push_back(p.xi_rate);
    for (int i = 0; i < dimension(); ++i) x[i] = std::clamp(x[i], lower_[i], upper_[i]);
    return x;
  }

  // Local derivative-free optimisation (Sbplx) from p; returns the best evaluation of the run. With
  // `evaluated` (p's own earlier evaluation) its transfers warm-start the first evaluation.
  Evaluation optimise(const ClosureParams& from, const PlannerOptions& options, std::string* stop,
                      nlopt::algorithm algorithm = nlopt::LN_SBPLX, const Evaluation* evaluated = nullptr) {
    problem_->resetWarmStart();
    if (evaluated != nullptr && !options.thesis_reference) problem_->warmStartFrom(*evaluated);
    Evaluation run_best = problem_->evaluate(toParams(toVector(from)), evaluated != nullptr);
    if (options.thesis_reference) return optimiseThesis(from, options, stop, run_best);
    nlopt::opt opt(algorithm, dimension());
    opt.set_lower_bounds(lower_);
    opt.set_upper_bounds(upper_);
    opt.set_initial_step(step_);
    opt.set_maxeval(options.local_max_evaluations);
    opt.set_xtol_rel(options.local_xtol);
    opt.set_ftol_abs(options.local_ftol);
    struct Context {
      ClosureSearch* self;
      Evaluation* run_best;
    } context{this, &run_best};
    opt.set_min_objective(
        [](const std::vector<double>& x, std::vector<double>&, void* data) {
          auto* c = static_cast<Context*>(data);
          if (c->self->problem_->outOfTime()) throw nlopt::forced_stop();
          Evaluation e = c->self->problem_->evaluate(c->self->toParams(x), true);
          if (e.penalised < c->run_best->penalised) *c->run_best = e;
          return e.penalised;
        },
        &context);
    std::vector<double> x = toVector(from);
    double f = 0.0;
    try {
      const nlopt::result r = opt.optimize(x, f);
      *stop = r == nlopt::MAXEVAL_REACHED ? "evaluation limit" : "converged";
    } catch (const nlopt::forced_stop&) {
      *stop = "time budget";
    } catch (const nlopt::roundoff_limited&) {
      *stop = "roundoff limited";
    } catch (const std::exception& ex) {
      *stop = std::string("optimiser error: ") + ex.what();
    }
    return run_best;
  }

  // The thesis' method (section 7): SLSQP on T_i + T_g + T_f with the worst rotor-limit violation as an
  // inequality constraint, gradients by forward differences, from the guess.
  Evaluation optimiseThesis(const ClosureParams& from, const PlannerOptions& options, std::string* stop,
                            Evaluation run_best) {
    struct Context {
      ClosureSearch* self;
      Evaluation* run_best;
      std::vector<double> last_x;
      Evaluation last;
      Evaluation at(const std::vector<double>& x) {
        if (x != last_x) {
          if (self->problem_->outOfTime()) throw nlopt::forced_stop();
          last = self->problem_->evaluate(self->toParams(x), false);
          last_x = x;
          if (last.feasible && (!run_best->feasible || last.cost < run_best->cost)) *run_best = last;
        }
        return last;
      }
    } context{this, &run_best, {}, {}};
    const auto value = [](Context* c, const std::vector<double>& x, bool constraint) {
      const Evaluation e = c->at(x);
      if (constraint) return e.closure.duration() > 0.0 ? e.violation : 100.0;
      return e.closure.duration() > 0.0 ? e.cost : 1e3;
    };
    struct Function {
      Context* context;
      bool constraint;
      decltype(value) f;
    };
    static const auto evaluate = [](const std::vector<double>& x, std::vector<double>& grad, void* data) {
      auto* fn = static_cast<Function*>(data);
      const double f0 = fn->f(fn->context, x, fn->constraint);
      if (!grad.empty()) {
        const ClosureSearch& search = *fn->context->self;
        for (size_t i = 0; i < x.size(); ++i) {
          std::vector<double> xh = x;
          double h = 1e-6 * std::max(1.0, std::abs(x[i]));
          if (x[i] + h > search.upper_[i]) h = -h;  // stay inside the bounds, as fmincon's differences do
          xh[i] += h;
          grad[i] = (fn->f(fn->context, xh, fn->constraint) - f0) / h;
        }
        fn->context->at(x);  // restore the cache to x
      }
      return f0;
    };
    Function objective{&context, false, value}, constraint{&context, true, value};
    nlopt::opt opt(nlopt::LD_SLSQP, dimension());
    opt.set_lower_bounds(lower_);
    opt.set_upper_bounds(upper_);
    opt.set_maxeval(options.local_max_evaluations);
    opt.set_xtol_rel(1e-4);
    opt.set_min_objective(evaluate, &objective);
    opt.add_inequality_constraint(evaluate, &constraint, 1e-3);
    std::vector<double> x = toVector(from);
    double f = 0.0;
    try {
      opt.optimize(x, f);
      *stop = "converged";
    } catch (const nlopt::forced_stop&) {
      *stop = "time budget";
    } catch (const std::exception& ex) {
      *stop = std::string("SLSQP stopped: ") + ex.what();
    }
    return run_best;
  }

  // Seed closures spread over zeta and the class' shape parameters, at T_g = T_g,min.
  std::vector<ClosureParams> seeds(const VehicleParams& vehicle, double min_grasp_duration) const {
    std::vector<ClosureParams> out;
    double lo = 0.0, hi = 0.0;
    horizontalXiInterval(vehicle.gripper_zenith, &lo, &hi);
    for (int k = 0; k < 6; ++k) {
      const double zeta = -M_PI + k * M_PI / 3.0;
      if (cls_ == ClosureClass::kHorizontal) {
        for (double xi : {lo + 0.4 * (hi - lo), hi}) {
          out.push_back(toParams({zeta, xi, min_grasp_duration}));
        }
      } else {
        for (double rate : {-1.0, 1.0}) {
          out.push_back(toParams({zeta, hi, min_grasp_duration, rate}));
        }
      }
    }
    return out;
  }

 private:
  CompoundProblem* problem_;
  ClosureClass cls_;
  int direction_;
  std::vector<double> lower_, upper_, step_;
};

void addTrajectorySamples(const VehicleParams& vehicle, PlanResult* r) {
  const double total = r->totalDuration();
  const int n = static_cast<int>(std::floor(total / r->sample_period + 1e-9));
  r->samples.clear();
  r->samples.reserve(n + 2);
  for (int i = 0; i <= n; ++i) r->samples.push_back(r->evaluate(vehicle, i * r->sample_period));
  if (total - n * r->sample_period > 1e-9) r->samples.push_back(r->evaluate(vehicle, total));
}

}  // namespace

const char* toString(PlanMode mode) {
  switch (mode) {
    case PlanMode::kGlobal: return "global";
    case PlanMode::kLocal: return "local";
    case PlanMode::kFixed: return "fixed";
  }
  return "unknown";
}

bool parsePlanMode(const std::string& name, PlanMode* out) {
  if (name.empty() || name == "global") {
    *out = PlanMode::kGlobal;
  } else if (name == "local") {
    *out = PlanMode::kLocal;
  } else if (name == "fixed") {
    *out = PlanMode::kFixed;
  } else {
    return false;
  }
  return true;
}

TrajectorySample PlanResult::evaluate(const VehicleParams& vehicle, double t) const {
  TrajectorySample s;
  t = std::clamp(t, 0.0, totalDuration());
  const VehicleParams flown =
      vehicle.withPayload(t <= approach_duration + grasp_duration ? approach_payload_mass : depart_payload_mass);
  s.time = t;
  const double t_g = approach_duration, t_f = approach_duration + grasp_duration;
  if (t < t_g) {
    s.phase = Phase::kApproach;
    s.flat = approach.evaluate(t);
  } else if (t <= t_f) {
    s.phase = Phase::kGrasp;
    s.flat = closure_trajectory.evaluate(t - t_g);
  } else {
    s.phase = Phase::kDepart;
    s.flat = depart.evaluate(t - t_f);
  }
  flatToState(flown, s.flat, &s.state);
  s.state.position = s.flat.position;
  s.state.velocity = s.flat.velocity;
  s.gripper_position = s.state.position + s.state.R_W_B * vehicle.gripperOffsetBody();
  s.target_position = closure_trajectory.targetPosition(t - t_g);
  return s;
}

GraspPlanner::GraspPlanner(const VehicleParams& vehicle, const PlannerOptions& options)
    : vehicle_(vehicle), options_(options) {}

std::string GraspPlanner::validate(const PlanRequest& req) const {
  const std::string vehicle_problem = vehicle_.validate();
  if (!vehicle_problem.empty()) return "vehicle parameters: " + vehicle_problem;
  std::string why;
  if (!(why = checkBoundary("initial", req.initial)).empty()) return why;
  if (!(why = checkBoundary("final", req.final)).empty()) return why;
  if (!(why = checkVector("target_position", req.target_position, kMaxPosition, "m")).empty()) return why;
  if (!(why = checkVector("target_velocity", req.target_velocity, kMaxVelocity, "m/s")).empty()) return why;
  std::ostringstream s;
  ClosureClass cls;
  if (!req.closure_class.empty() && req.closure_class != "auto" &&
      !parseClosureClass(req.closure_class, &cls)) {
    s << "unknown closure_class '" << req.closure_class << "' (expected auto, horizontal or vertical)";
    return s.str();
  }
  PlanMode mode;
  if (!parsePlanMode(req.mode, &mode)) {
    s << "unknown mode '" << req.mode << "' (expected global, local or fixed)";
    return s.str();
  }
  if (!std::isfinite(req.sample_period) || (req.sample_period > 0.0 && (req.sample_period < 1e-4 ||
                                                                        req.sample_period > 1.0))) {
    s << "sample_period = " << req.sample_period << " s is outside [0.0001, 1] s (<= 0 means 0.01 s)";
    return s.str();
  }
  if (!std::isfinite(req.min_grasp_duration) || req.min_grasp_duration > options_.max_grasp_duration) {
    s << "min_grasp_duration = " << req.min_grasp_duration << " s is above the planner's maximum closure "
      << "duration " << options_.max_grasp_duration << " s (<= 0 means the vehicle default)";
    return s.str();
  }
  for (const auto& [name, m] : {std::pair<const char*, double>{"approach_payload_mass", req.approach_payload_mass},
                                {"depart_payload_mass", req.depart_payload_mass}}) {
    if (!std::isfinite(m) || m < 0.0) {
      s << name << " = " << m << " kg must be finite and >= 0";
      return s.str();
    }
    const std::string loaded = vehicle_.withPayload(m).validate();
    if (!loaded.empty()) {
      s << "with " << name << " = " << m << " kg held: " << loaded;
      return s.str();
    }
  }
  // Boundary states must be flyable: thrust direction defined and rotor forces within limits.
  for (const auto& [name, b, m] :
       {std::tuple<const char*, const FlatBoundary*, double>{"initial", &req.initial, req.approach_payload_mass},
        {"final", &req.final, req.depart_payload_mass}}) {
    VehicleState state;
    const FlatMapStatus status = flatToState(vehicle_.withPayload(m), b->toFlatOutput(), &state);
    if (status != FlatMapStatus::kOk) {
      s << name << " state is singular for the flat map: " << toString(status);
      return s.str();
    }
    const double lo = state.rotor_forces.minCoeff(), hi = state.rotor_forces.maxCoeff();
    if (lo < vehicle_.min_rotor_force - 1e-9 || hi > vehicle_.max_rotor_force + 1e-9) {
      s << name << " state needs rotor forces in [" << lo << ", " << hi << "] N, outside the limits ["
        << vehicle_.min_rotor_force << ", " << vehicle_.max_rotor_force << "] N";
      return s.str();
    }
  }
  if (mode != PlanMode::kGlobal) {
    const ClosureParams& g = req.guess;
    if (!std::isfinite(g.zeta) || !std::isfinite(g.xi) || !std::isfinite(g.xi_rate) ||
        !std::isfinite(g.duration)) {
      return "guess has a non-finite parameter";
    }
    if (!(g.duration > 0.0) || g.duration > options_.max_grasp_duration) {
      s << "guess.duration = " << g.duration << " s is outside (0, " << options_.max_grasp_duration << "] s";
      return s.str();
    }
    if (!req.closure_class.empty() && req.closure_class != "auto" && cls != g.closure_class) {
      s << "closure_class '" << req.closure_class << "' contradicts guess.closure_class '"
        << toString(g.closure_class) << "'";
      return s.str();
    }
  }
  return "";
}

PlanResult GraspPlanner::plan(const PlanRequest& req) const {
  const Clock::time_point start = Clock::now();
  PlanResult result;
  result.message = validate(req);
  if (!result.message.empty()) {
    result.planning_time = elapsed(start);
    return result;
  }
  PlanMode mode = PlanMode::kGlobal;
  parsePlanMode(req.mode, &mode);
  const double t_g_min = req.min_grasp_duration > 0.0 ? req.min_grasp_duration : vehicle_.min_grasp_duration;
  result.sample_period = req.sample_period > 0.0 ? req.sample_period : 0.01;
  result.approach_payload_mass = req.approach_payload_mass;
  result.depart_payload_mass = req.depart_payload_mass;
  const VehicleParams approach_vehicle = vehicle_.withPayload(req.approach_payload_mass);
  const VehicleParams depart_vehicle = vehicle_.withPayload(req.depart_payload_mass);

  CompoundProblem problem(approach_vehicle, depart_vehicle, options_, req, start);
  std::string stop = "done";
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
  } else if (mode == PlanMode::kLocal) {
    ClosureSearch search(&problem, vehicle_, options_, req.guess.closure_class,
                         req.guess.direction >= 0 ? 1 : -1, t_g_min);
    ClosureParams from = req.guess;
    from.duration = std::max(from.duration, t_g_min);
    chosen = search.optimise(from, options_, &stop);
  } else {
    std::vector<std::pair<ClosureClass, int>> candidates;
    const bool any = req.closure_class.empty() || req.closure_class == "auto";
    if (any || req.closure_class == "horizontal") {
      candidates.push_back({ClosureClass::kHorizontal, 1});
      candidates.push_back({ClosureClass::kHorizontal, -1});
    }
    if (any || req.closure_class == "vertical") candidates.push_back({ClosureClass::kVertical, 1});
    std::vector<ClosureSearch> searches;
    for (const auto& [cls, direction] : candidates) {
      searches.emplace_back(&problem, vehicle_, options_, cls, direction, t_g_min);
    }
    // The thesis' own method, one local run from the guess, comes first: global is never worse than
    // local for the same request, even when the budget stops the exploration.
    if (req.guess.duration > 0.0) {
      for (size_t c = 0; c < candidates.size(); ++c) {
        if (candidates[c].first != req.guess.closure_class ||
            (candidates[c].first == ClosureClass::kHorizontal &&
             candidates[c].second != (req.guess.direction >= 0 ? 1 : -1))) {
          continue;
        }
        ClosureParams from = req.guess;
        from.duration = std::max(from.duration, t_g_min);
        std::string s;
        searches[c].optimise(from, options_, &s);
        if (s == "time budget") stop = s;
      }
    }
    // Seed closures spread over every class/direction; the seeds chain warm starts (neighbouring
    // closures have similar transfer durations).
    std::vector<std::vector<Evaluation>> seeded(candidates.size());
    for (size_t c = 0; c < candidates.size(); ++c) {
      problem.resetWarmStart();
      for (const ClosureParams& p : searches[c].seeds(vehicle_, t_g_min)) {
        if (problem.outOfTime()) {
          stop = "time budget";
          break;
        }
        seeded[c].push_back(problem.evaluate(p, options_.warm_start_seeds));
      }
      std::sort(seeded[c].begin(), seeded[c].end(),
                [](const Evaluation& a, const Evaluation& b) { return a.penalised < b.penalised; });
    }
    // Explore: a local run from the best seeds of every class/direction.
    for (int run = 0; run < options_.global_local_runs && !problem.outOfTime(); ++run) {
      for (size_t c = 0; c < candidates.size() && !problem.outOfTime(); ++c) {
        if (run >= static_cast<int>(seeded[c].size())) continue;
        std::string s;
        searches[c].optimise(seeded[c][run].params, options_, &s, options_.explore_algorithm, &seeded[c][run]);
        if (s == "time budget") stop = s;
      }
    }
    // Polish the best closure found with the robust simplex (Sbplx).
    if (options_.polish && problem.best().feasible && !problem.outOfTime()) {
      const Evaluation best = problem.best();
      const ClosureParams& b = best.params;
      for (size_t c = 0; c < candidates.size(); ++c) {
        if (candidates[c].first != b.closure_class ||
            (b.closure_class == ClosureClass::kHorizontal && candidates[c].second != b.direction)) {
          continue;
        }
        std::string s;
        searches[c].optimise(b, options_, &s, nlopt::LN_SBPLX, &best);
        if (s == "time budget") stop = s;
      }
    }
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
    if (stop == "time budget") s << " (stopped by the " << options_.time_budget << " s planning budget)";
    result.message = s.str();
    result.planning_time = elapsed(start);
    return result;
  }

  // Guarantee the limits at the dense check's resolution (see repairTransfer), then publish.
  {
    FlatBoundary final_state = req.final;
    final_state.yaw = unwrapNear(final_state.yaw, chosen.closure.evaluate(chosen.params.duration).yaw);
    chosen.approach = repairTransfer(approach_vehicle, req.initial, FlatBoundary::fromFlatOutput(chosen.closure.evaluate(0.0)),
                                     options_.transfer, chosen.approach, options_.verify_dt);
    chosen.depart = repairTransfer(depart_vehicle, FlatBoundary::fromFlatOutput(chosen.closure.evaluate(chosen.params.duration)),
                                   final_state, options_.transfer, chosen.depart, options_.verify_dt);
    if (!chosen.approach.feasible || !chosen.depart.feasible) {
      result.message = "no feasible plan: the best closure's transfers fail the dense rotor-limit check";
      result.planning_time = elapsed(start);
      return result;
    }
  }
  result.closure = chosen.params;
  result.closure.zeta = wrapToPi(result.closure.zeta);  // R_z is 2 pi periodic: report it in (-pi, pi]
  result.closure_trajectory = chosen.closure;
  result.approach = chosen.approach.trajectory;
  result.depart = chosen.depart.trajectory;
  result.approach_duration = chosen.approach.duration;
  result.grasp_duration = chosen.params.duration;
  result.depart_duration = chosen.depart.duration;
  result.grasp_start = chosen.closure.evaluate(0.0);
  result.grasp_end = chosen.closure.evaluate(chosen.params.duration);
  // Dense check of the whole plan at verify_dt, independent of the search's sampling: the transfers'
  // is repairTransfer's, the closure's follows.
  result.max_violation = std::max(chosen.approach.violation, chosen.depart.violation);
  for (double tau = 0.0; tau <= result.grasp_duration + 1e-12; tau += options_.verify_dt) {
    VehicleState state;
    if (flatToState(approach_vehicle, result.closure_trajectory.evaluate(tau), &state) != FlatMapStatus::kOk) {
      result.max_violation = std::max(result.max_violation, kSingularViolation);
      continue;
    }
    result.max_violation = std::max({result.max_violation, state.rotor_forces.maxCoeff() - vehicle_.max_rotor_force,
                                     vehicle_.min_rotor_force - state.rotor_forces.minCoeff()});
  }
  addTrajectorySamples(vehicle_, &result);
  result.success = true;
  std::ostringstream s;
  s << toString(mode) << " plan: " << toString(chosen.params.closure_class) << " closure";
  if (chosen.params.closure_class == ClosureClass::kHorizontal) {
    s << " (direction " << (chosen.params.direction > 0 ? "+1" : "-1") << ")";
  }
  s << ", T_i = " << result.approach_duration << " s, T_g = " << result.grasp_duration
    << " s, T_f = " << result.depart_duration << " s, total " << result.totalDuration() << " s, "
    << result.evaluations << " evaluations (" << stop << ")";
  result.message = s.str();
  result.planning_time = elapsed(start);
  return result;
}

}  // namespace quad_grasp_planner
