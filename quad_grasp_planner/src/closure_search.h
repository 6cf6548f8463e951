// The search over one closure class and direction: bounds and steps of the closure parameters, the
// local derivative-free optimisation (Sbplx), the thesis-faithful reference (SLSQP with forward
// differences that stay inside the bounds, section 7), and the seed closures of the global strategy.
// Internal to the planner library (grasp_planner.cpp).
#pragma once

#include <nlopt.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "compound_problem.h"
#include "quad_grasp_planner/geometry.h"

namespace quad_grasp_planner {
namespace detail {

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
  const CompoundProblem& problem() const { return *problem_; }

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
  Evaluation optimise(const ClosureParams& from, const PlannerOptions& options, StopReason* stop,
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
      *stop = r == nlopt::MAXEVAL_REACHED ? StopReason::kEvaluationLimit : StopReason::kConverged;
    } catch (const nlopt::forced_stop&) {
      *stop = StopReason::kTimeBudget;
    } catch (const nlopt::roundoff_limited&) {
      *stop = StopReason::kRoundoff;
    } catch (const std::exception& ex) {
      *stop = StopReason::kOptimiserError;
      problem_->noteFailure(std::string("optimiser error: ") + ex.what());
    }
    return run_best;
  }

  // The thesis' method (section 7): SLSQP on T_i + T_g + T_f with the worst rotor-limit violation as an
  // inequality constraint, gradients by forward differences, from the guess.
  Evaluation optimiseThesis(const ClosureParams& from, const PlannerOptions& options, StopReason* stop,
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
      *stop = StopReason::kConverged;
    } catch (const nlopt::forced_stop&) {
      *stop = StopReason::kTimeBudget;
    } catch (const std::exception& ex) {
      *stop = StopReason::kOptimiserError;
      problem_->noteFailure(std::string("SLSQP stopped: ") + ex.what());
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

}  // namespace detail
}  // namespace quad_grasp_planner
