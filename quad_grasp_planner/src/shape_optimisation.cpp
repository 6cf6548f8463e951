// Transfers with extra control points, placed by SLSQP: see shape_optimisation.h.
#include "quad_grasp_planner/shape_optimisation.h"

#include "shape_constraints.h"
#include "sqp.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <nlopt.hpp>
#include <sstream>
#include <vector>


namespace quad_grasp_planner {
namespace {

using detail::kPerSample;
using detail::ShapeConstraints;
using detail::sampleGrid;
using detail::SqpOptions;
using detail::SqpResult;
using detail::minimiseLinearSqp;

// The time step of the rotor forces' forward difference with a motor lag [s] (ShapeConstraints::lag_step).
constexpr double kLagStep = 0.002;
// A warm start (optimiseFrom): sampled at least this densely (per knot span); its local maxima of the
// constraints within kWarmPeakRoom of their limits become samples too, and its rows within kWarmActiveRoom
// the first QP's active set [N]. Measured on meeting_benchmark's re-plans (doc/optimality.md, "Faster warm
// re-plans").
constexpr int kWarmSamplesPerSpan = 6;
constexpr double kWarmPeakRoom = 0.5;
constexpr double kWarmActiveRoom = 0.05;

double denseViolation(const VehicleParams& vehicle, const TransferTrajectory& t, double dt, double max_tilt) {
  MinTimeTransferOptions limits;
  limits.max_tilt = max_tilt < M_PI ? max_tilt : kNoTiltLimit;
  return denseTransferViolation(vehicle, t, dt, limits).value;
}

ShapeResult optimiseFrom(const VehicleParams& vehicle, const FlatBoundary& start, const FlatBoundary& end,
                         const TransferTrajectory& initial, const ShapeOptions& options, double dt);

// From an infeasible z, the minimax of the violation: min s over (z, s) s.t. c_i(z) <= s, until s is a
// little below zero (the sampled constraints then hold with room) or the evaluations run out. A min-T
// search from an infeasible start wanders (its merit function trades T against violation); this one
// only looks for room.
// The minimax's constraints over x = (z, s): c_i(z) - s <= 0, their Jacobian (dc/dz, -1); both
// restorations below evaluate them.
struct ShiftedConstraints {
  ShiftedConstraints(ShapeConstraints* p, int variables)
      : problem(p), n(variables), m(kPerSample * static_cast<int>(p->grid.size())), jacobian(static_cast<size_t>(m) * n) {}
  // (z, s) with s 0.1 N above the largest row at z.
  std::vector<double> start(const std::vector<double>& z) const {
    std::vector<double> c(m), x = z;
    problem->constraints(z.data(), c.data());
    x.push_back(*std::max_element(c.begin(), c.end()) + 0.1);
    return x;
  }
  void operator()(const double* x, double* c, double* grad) {
    ++problem->iterations;
    problem->constraints(x, c, grad != nullptr ? jacobian.data() : nullptr);
    for (int r = 0; r < m; ++r) {
      c[r] -= x[n];
      if (grad == nullptr) continue;
      std::copy_n(jacobian.data() + static_cast<size_t>(r) * n, n, grad + static_cast<size_t>(r) * (n + 1));
      grad[static_cast<size_t>(r) * (n + 1) + n] = -1.0;
    }
  }
  ShapeConstraints* problem;
  int n, m;
  std::vector<double> jacobian;  // dc/dz, m x n
};

void restoreFeasibility(ShapeConstraints* problem, const std::vector<double>& lower, const std::vector<double>& upper,
                        int max_evaluations, std::vector<double>* z) {
  ShiftedConstraints shifted(problem, static_cast<int>(z->size()));
  const unsigned n = static_cast<unsigned>(z->size());
  nlopt::opt opt(nlopt::LD_SLSQP, n + 1);
  opt.set_min_objective(
      [](unsigned n1, const double* x, double* grad, void*) {
        if (grad != nullptr) {
          std::fill(grad, grad + n1, 0.0);
          grad[n1 - 1] = 1.0;
        }
        return x[n1 - 1];
      },
      nullptr);
  opt.add_inequality_mconstraint(
      [](unsigned, double* c, unsigned, const double* x, double* grad, void* raw) {
        (*static_cast<ShiftedConstraints*>(raw))(x, c, grad);
      },
      &shifted, std::vector<double>(static_cast<size_t>(shifted.m), 1e-6));
  std::vector<double> lo = lower, hi = upper, x = shifted.start(*z);
  lo.push_back(-HUGE_VAL);
  hi.push_back(HUGE_VAL);
  opt.set_lower_bounds(lo);
  opt.set_upper_bounds(hi);
  opt.set_stopval(-0.25);  // [N]: room for what happens between the samples
  opt.set_maxeval(max_evaluations);
  opt.set_xtol_rel(1e-9);
  double s = x.back();
  try {
    opt.optimize(x, s);
  } catch (const std::exception&) {
    // x holds the last iterate: whatever room it found is kept
  }

  z->assign(x.begin(), x.end() - 1);
}

// The same minimax by our SQP (with the SQP solver): min s over (z, s) s.t. c_i(z) - s <= 0, s >= -0.25 N
// (the room asked: the SQP stops there), in a quarter as many QPs as SLSQP is given evaluations (each QP
// takes about four). SLSQP's ends 0.1-0.6 N outside in most of its calls on the section 6.6 transfers,
// and which of them a later round still gets into depends on rounding (doc/optimality.md).
void restoreFeasibilitySqp(ShapeConstraints* problem, const std::vector<double>& lower, const std::vector<double>& upper,
                           int max_evaluations, double max_time, std::vector<double>* z) {
  ShiftedConstraints shifted(problem, static_cast<int>(z->size()));
  std::vector<double> g(z->size() + 1, 0.0), lo = lower, hi = upper;
  g.back() = 1.0;
  lo.push_back(-0.25);
  hi.push_back(HUGE_VAL);
  SqpOptions sqp;
  sqp.max_iterations = std::max(1, max_evaluations / 4);
  sqp.max_time = std::max(1e-3, max_time);
  const SqpResult r = minimiseLinearSqp(
      g, shifted.m, [&](const double* x, double* c, double* jacobian) { shifted(x, c, jacobian); }, lo, hi,
      shifted.start(*z), sqp);
  z->assign(r.z.begin(), r.z.end() - 1);
}

// Whether `t` is already in the space the options ask (as many extra points of each, the same continuity):
// a warm start, e.g. a re-plan's departure from the flown one.
bool inAskedSpace(const TransferTrajectory& t, const ShapeOptions& options) {
  const auto points = [](int k) { return std::clamp(k, 0, TransferTrajectory::kMaxExtraControlPoints); };
  return t.interiorPoints().rows() == points(options.extra_control_points) &&
         t.interiorYaw().rows() == points(options.extra_yaw_points) && t.continuity() == options.continuity;
}

// The result that keeps `initial`, with its dense-check violation.
ShapeResult unchanged(const VehicleParams& vehicle, const TransferTrajectory& initial, const ShapeOptions& options,
                      double dt) {
  ShapeResult result;
  result.trajectory = initial;
  result.violation = denseViolation(vehicle, initial, dt, options.max_tilt);
  return result;
}

}  // namespace

double maxTransferTilt(const VehicleParams& vehicle, const TransferTrajectory& transfer, double dt) {
  double tilt = 0.0;
  if (!(transfer.duration() > 0.0)) return tilt;  // none (MODE_TRANSFER plans no approach)
  const int n = std::max(1, static_cast<int>(std::ceil(transfer.duration() / dt)));
  for (int i = 0; i <= n; ++i) {
    VehicleState state;
    if (flatToState(vehicle, transfer.evaluate(std::min(transfer.duration(), i * dt)), &state) != FlatMapStatus::kOk) {
      return M_PI;
    }
    tilt = std::max(tilt, std::acos(std::clamp(state.R_W_B(2, 2), -1.0, 1.0)));
  }
  return tilt;
}

ShapeResult optimiseTransferShape(const VehicleParams& vehicle, const FlatBoundary& start, const FlatBoundary& end,
                                  const TransferTrajectory& initial, const ShapeOptions& options, double dt) {
  ShapeResult result = unchanged(vehicle, initial, options, dt);
  const int extra = std::clamp(options.extra_control_points, 0, TransferTrajectory::kMaxExtraControlPoints);
  if (extra == 0 && initial.continuity() == options.continuity) {
    result.message = "no extra control points";
    return result;
  }
  // Continuation: `continuation` times as many points first (half by default; down to 2); the answer,
  // refitted, is the starting point.
  // A start already in the asked space (a re-plan's, from the flown transfer) is where it is to start.
  const bool warm = inAskedSpace(initial, options);
  const double ratio = std::clamp(options.continuation, 0.1, 0.9);
  const int coarse_points = extra > 1 ? std::clamp(static_cast<int>(extra * ratio), 1, extra - 1) : 0;
  if (extra > 2 && !warm && coarse_points >= options.coarsest_points) {
    ShapeOptions coarse = options;
    coarse.extra_control_points = coarse_points;
    coarse.extra_yaw_points = static_cast<int>(options.extra_yaw_points * ratio);
    coarse.time_budget = 0.5 * options.time_budget;
    const ShapeResult first = optimiseTransferShape(vehicle, start, end, initial, coarse, dt);
    if (first.improved) {
      ShapeOptions fine = options;
      fine.time_budget = options.time_budget - 0.5 * options.time_budget;
      ShapeResult refined = optimiseFrom(vehicle, start, end, first.trajectory, fine, dt);
      refined.iterations += first.iterations;
      refined.margin_misses += first.margin_misses;
      if (!refined.improved) {
        refined = first;
      }
      return refined;
    }
  }
  return optimiseFrom(vehicle, start, end, initial, options, dt);
}

namespace {

ShapeResult optimiseFrom(const VehicleParams& vehicle, const FlatBoundary& start, const FlatBoundary& end,
                         const TransferTrajectory& initial, const ShapeOptions& options, double dt) {
  ShapeResult result = unchanged(vehicle, initial, options, dt);
  const int extra = std::clamp(options.extra_control_points, 0, TransferTrajectory::kMaxExtraControlPoints);
  const int extra_yaw = std::clamp(options.extra_yaw_points, 0, TransferTrajectory::kMaxExtraControlPoints);
  ShapeConstraints problem(&vehicle, &start, &end, extra, extra_yaw, std::cos(std::min(options.max_tilt, M_PI)));
  problem.continuity = options.continuity;
  problem.rate_margin = std::max(0.0, options.rate_margin);
  problem.motor_lag = std::max(0.0, options.motor_lag);
  problem.lag_step = kLagStep / std::max(initial.duration(), 10.0 * kLagStep);
  // A start already in the asked space (a re-plan's, from the flown transfer: warm) sits near an optimum
  // of the refined grid it was shaped on, which the uniform one does not see. Sampled at least
  // kWarmSamplesPerSpan a span, its first round rarely needs another (below).
  const bool same_space = inAskedSpace(initial, options);
  problem.grid = sampleGrid(TransferTrajectory::baseSpans(options.continuity) + extra,
                            TransferTrajectory::baseYawSpans(options.continuity) + extra_yaw,
                            std::max({2, options.samples_per_span, same_space ? kWarmSamplesPerSpan : 0}), {},
                            options.continuity == TransferTrajectory::Continuity::kC3);
  problem.prepareBasis();
  std::unique_ptr<detail::ForkJoin> fork;
  if (options.evaluation_threads >= 2) {
    fork = std::make_unique<detail::ForkJoin>();
    problem.fork = fork.get();
  }
  // The shape margin, where the transfer's own boundary states (fixed: the request's and the closure's)
  // leave less room than it asks: half of what they leave, as GraspPlanner::marginFor does with the
  // rotor-force margin. Otherwise no shape keeps it at the first or last sample, and the search spends
  // its whole budget finding that out (re-plans then arrive too late to be flown).
  double margin = std::max(0.0, options.margin);
  if (margin > 0.0) {
    double row[kPerSample];
    for (const FlatBoundary* b : {&start, &end}) {
      if (!problem.pointConstraints(b->toFlatOutput(), row)) continue;  // (back_off 0 here)
      const double room = -*std::max_element(row, row + 8) - 0.01;  // the eight rotor rows (the tilt's is the ninth)
      if (room < margin) margin = std::max(0.0, 0.5 * room);
    }
  }
  const TransferTrajectory fitted = initial.withExtraPoints(extra, extra_yaw, options.continuity);
  // Made smoother than it is: any transfer of the asked continuity that passes is kept, longer or not.
  const bool converting = initial.continuity() != options.continuity;
  const int n = 1 + 3 * extra + extra_yaw;
  std::vector<double> z(n);
  // The fitted shape is not quite the initial one: start with room. A start in the asked space that passes
  // is its own fit: it starts where it is.
  z[0] = (same_space && result.violation <= 0.0 ? 1.0 : 1.05) * initial.duration();
  for (int i = 0; i < extra; ++i) {
    for (int a = 0; a < 3; ++a) z[1 + 3 * i + a] = fitted.interiorPoints()(i, a);
  }
  for (int i = 0; i < extra_yaw; ++i) z[1 + 3 * extra + i] = fitted.interiorYaw()(i);
  unsigned m = static_cast<unsigned>(kPerSample * problem.grid.size());
  std::vector<double> lower(n, -HUGE_VAL), upper(n, HUGE_VAL);
  lower[0] = 0.05;
  // From a feasible start the answer is shorter; from an infeasible one it may have to be longer.
  upper[0] = result.violation <= 0.0 && !converting ? 1.1 * initial.duration() : std::max(3.0 * initial.duration(), 30.0);
  // Each SLSQP round gets only the constraint rows within screen_rows of their limit where it starts: its
  // subproblem's cost grows with the rows, and the far ones are inactive at the answer (the dense check
  // after the round sees all of them, and the next round's screen too).
  struct Screened {
    ShapeConstraints* problem;
    unsigned n;
    std::vector<unsigned> rows;
    std::vector<double> values, jacobian;
  } screened{&problem, static_cast<unsigned>(n), {}, std::vector<double>(m), {}};
  const bool slsqp = options.solver != ShapeSolver::kSqp;  // (the SQP takes every row: no copy of the Jacobian)
  if (slsqp) screened.jacobian.resize(static_cast<size_t>(m) * n);
  detail::SqpWorkspace workspace;  // the SQP's buffers, for every round
  const bool screening = options.screen_rows > 0.0;
  const auto screen = [&] {
    screened.rows.clear();
    if (!screening) {  // every row: nothing to evaluate
      for (unsigned r = 0; r < m; ++r) screened.rows.push_back(r);
      return;
    }
    problem.constraints(z.data(), screened.values.data());
    const auto largest = std::max_element(screened.values.begin(), screened.values.end()) - screened.values.begin();
    for (unsigned r = 0; r < m; ++r) {
      if (screened.values[r] > -options.screen_rows || r == largest) screened.rows.push_back(r);
    }
  };
  const auto solver = [&](double max_time) {
    nlopt::opt opt(nlopt::LD_SLSQP, n);
    opt.set_min_objective(
        [](unsigned n, const double* x, double* grad, void*) {
          if (grad != nullptr) {
            std::fill(grad, grad + n, 0.0);
            grad[0] = 1.0;
          }
          return x[0];
        },
        nullptr);
    opt.add_inequality_mconstraint(
        [](unsigned rows, double* c, unsigned n, const double* x, double* grad, void* data) {
          Screened& s = *static_cast<Screened*>(data);
          ++s.problem->iterations;
          if (rows == s.values.size()) {  // every row, in order: straight into NLopt's buffers
            s.problem->constraints(x, c, grad);
            return;
          }
          s.problem->constraints(x, s.values.data(), grad != nullptr ? s.jacobian.data() : nullptr);
          for (unsigned k = 0; k < rows; ++k) {
            c[k] = s.values[s.rows[k]];
            if (grad != nullptr) std::copy_n(s.jacobian.data() + static_cast<size_t>(s.rows[k]) * n, n, grad + static_cast<size_t>(k) * n);
          }
        },
        &screened, std::vector<double>(screened.rows.size(), 1e-6));
    opt.set_lower_bounds(lower);
    opt.set_upper_bounds(upper);
    opt.set_xtol_rel(options.tolerance);
    opt.set_maxeval(options.max_iterations);
    opt.set_maxtime(max_time);
    return opt;
  };
  // Samples miss what happens between them: a solution the dense check refuses is solved again, from
  // where it ended, with the constraints backed off by twice what the check found.
  const auto started = std::chrono::steady_clock::now();
  const auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count(); };
  const std::vector<double> z_start = z;
  // The margins (constant and per body rate) hold at every sample of an accepted answer, to 1 mN; the
  // numerical back-off beyond them is not asked for.
  std::vector<double> held(m);
  const auto marginsHeld = [&] {
    if (margin <= 0.0 && problem.rate_margin <= 0.0) return true;
    const double back_off = problem.back_off;
    problem.back_off = margin;
    problem.constraints(z.data(), held.data());
    problem.back_off = back_off;
    return *std::max_element(held.begin(), held.end()) <= 1e-3;
  };
  // The instants where the trial breaks the sampled constraints between the samples (local maxima of the
  // largest row on the dense check's grid; with a motor lag, of the rows that bound the command) become
  // samples; false when there is none new, or the grid has grown to four times its size.
  const size_t max_samples = 4 * problem.grid.size();
  // The SQP's last active set starts the next round's first QP (from the same point, on the same or a
  // refined grid: a cold first QP at 24 + 12 points takes some 850 add / drop steps).
  std::vector<int> warm_rows;
  const auto addViolatedInstants = [&](double threshold) {
    const int steps = std::max(2, static_cast<int>(std::ceil(problem.trial.duration() / dt)));
    std::vector<double> worst(steps + 1);
    double row[kPerSample];
    for (int i = 0; i <= steps; ++i) {
      problem.valuesAt(static_cast<double>(i) / steps, row);
      worst[i] = *std::max_element(row, row + kPerSample);
    }
    std::vector<double> added;
    for (int i = 0; i <= steps && problem.grid.size() + added.size() < max_samples; ++i) {
      if (worst[i] <= threshold || (i > 0 && worst[i - 1] > worst[i]) || (i < steps && worst[i + 1] >= worst[i])) continue;
      const double at = static_cast<double>(i) / steps;
      const bool known = std::any_of(problem.grid.begin(), problem.grid.end(),
                                     [&](double g) { return std::abs(g - at) < 0.5 / steps; });
      if (!known) added.push_back(at);
    }
    if (added.empty()) return false;
    const std::vector<double> old_grid = problem.grid;
    const int old_m = static_cast<int>(m);
    problem.grid.insert(problem.grid.end(), added.begin(), added.end());
    std::sort(problem.grid.begin(), problem.grid.end());
    problem.prepareBasis();
    m = static_cast<unsigned>(kPerSample * problem.grid.size());
    // The last QP's active rows, renumbered: the old samples keep their instants, the bounds' rows follow
    // the constraints'.
    for (int& row : warm_rows) {
      if (row >= old_m) {
        row += static_cast<int>(m) - old_m;
        continue;
      }
      const double at = old_grid[row / kPerSample];
      const auto j = std::lower_bound(problem.grid.begin(), problem.grid.end(), at) - problem.grid.begin();
      row = static_cast<int>(j) * kPerSample + row % kPerSample;
    }
    screened.values.resize(m);
    if (slsqp) screened.jacobian.resize(static_cast<size_t>(m) * n);
    held.resize(m);
    return true;
  };
  const double start_back_off = 0.01 + margin;  // [N], each search's first
  const auto rounds = [&] {
    problem.back_off = start_back_off;
    for (int round = 0; round < 12 && elapsed() < options.time_budget; ++round) {
      bool converged = false;
      if (options.solver == ShapeSolver::kSqp) {
        // Our SQP: every row, the QP works first with those near their limit (sqp.h).
        SqpOptions sqp;
        sqp.max_iterations = options.max_iterations;
        sqp.xtol_rel = options.tolerance;
        // Done when the QP sees less than stop_gain of T to gain (sqp.h: the creep after that moves T by
        // tenths of a per cent in as many iterations again; doc/optimality.md, "Fewer SQP iterations").
        sqp.predicted_rel = options.stop_gain;
        sqp.max_time = std::max(1e-3, options.time_budget - elapsed());
        std::vector<double> g(n, 0.0);
        g[0] = 1.0;
        const SqpResult r = minimiseLinearSqp(
            g, static_cast<int>(m), [&](const double* x, double* c, double* jacobian) {
              ++problem.iterations;
              problem.constraints(x, c, jacobian);
            },
            lower, upper, z, sqp, warm_rows, &workspace);
        z = r.z;
        warm_rows = r.active;
        converged = r.status.rfind("converged", 0) == 0;
      } else {
        screen();
        nlopt::opt opt = solver(std::max(1e-3, options.time_budget - elapsed()));
        double T = z[0];
        try {
          opt.optimize(z, T);
        } catch (const std::exception& e) {
          result.message = std::string("SLSQP: ") + e.what();  // z holds the last iterate
        }
      }
      if (options.solver != ShapeSolver::kSqp && screened.rows.size() < m) {
        // A row left out that the answer breaks at its sample: solve again with it, not backed off.
        problem.constraints(z.data(), screened.values.data());
        bool missed = false;
        for (unsigned r = 0, k = 0; r < m && !missed; ++r) {
          if (k < screened.rows.size() && screened.rows[k] == r) {
            ++k;
          } else {
            missed = screened.values[r] > 0.0;
          }
        }
        if (missed) continue;
      }
      problem.build(z.data());
      const double g = denseViolation(vehicle, problem.trial, dt, options.max_tilt);
      if (g <= 0.0 && !marginsHeld()) {
        // Within the limits, but not the room the margins ask at every sample (SLSQP stopped outside
        // its own rows): from here, again. The dense check sees the limits only.
        ++result.margin_misses;
        continue;
      }
      if (g <= 0.0) {
        // SLSQP often stops on a small step well before a local optimum: go on from there while it gains.
        // From an infeasible start, any feasible answer is a gain.
        const bool restored = result.violation > 0.0 || result.trajectory.continuity() != options.continuity;
        const bool gained = restored || problem.trial.duration() < result.trajectory.duration() * (1.0 - 1e-3);
        if (restored || problem.trial.duration() < result.trajectory.duration() - 1e-6) {
          result.trajectory = problem.trial;
          result.violation = g;
          result.improved = true;
        }
        // Our SQP stopped on its own test (no step, or less than stop_gain of T to gain): a round from
        // the same point, on the same samples, would stop there again.
        if (!gained || converged) break;
        continue;
      }
      // Between the samples: where the 1 ms check finds the sampled constraints broken, those instants
      // become samples too, and the round is solved again (the exchange of constraint points). Only when
      // that finds no new instant are all constraints backed off, by twice the violation: a global
      // back-off keeps the whole transfer that far from the limits for a peak at one place (0.5-1.2 N
      // for 0.25-0.6 N between samples, and 10-20 % of T with 16 points).
      if (options.refine_samples && addViolatedInstants(1e-6)) continue;
      problem.back_off += 2.0 * g;
    }
  };
  // A warm start: its own near-active peaks become samples too (the first round would otherwise leave it
  // for a shape that breaks the limits between the samples, and the next find those instants again), and
  // its rows at or near their limits start the first QP's active set, the nearest first.
  if (same_space && options.refine_samples) {
    problem.build(z.data());
    addViolatedInstants(-kWarmPeakRoom);
    std::vector<double> c(m);
    problem.back_off = start_back_off;
    problem.constraints(z.data(), c.data());
    for (unsigned r = 0; r < m; ++r) {
      if (c[r] > -kWarmActiveRoom) warm_rows.push_back(static_cast<int>(r));
    }
    std::sort(warm_rows.begin(), warm_rows.end(), [&](int a, int b) { return c[a] > c[b]; });
    if (warm_rows.size() > static_cast<size_t>(n)) warm_rows.resize(n);
  }
  rounds();
  // From an infeasible start whose min-T search found nothing: first look for room (minimax of the
  // violation), then search min T from there. Either path alone fails on some of the section 6.6
  // transfers the other restores.
  if (result.violation > 0.0 && elapsed() < options.time_budget) {
    z = z_start;
    problem.back_off = start_back_off;
    if (options.solver == ShapeSolver::kSqp) {
      restoreFeasibilitySqp(&problem, lower, upper, 2 * options.max_iterations, options.time_budget - elapsed(), &z);
    } else {
      restoreFeasibility(&problem, lower, upper, 2 * options.max_iterations, &z);
    }
    problem.build(z.data());
    const double g = denseViolation(vehicle, problem.trial, dt, options.max_tilt);
    if (g <= 0.0) {
      result.trajectory = problem.trial;
      result.violation = g;
      result.improved = true;
      upper[0] = 1.1 * z[0];
    }
    rounds();
  }
  result.iterations = problem.iterations;
  if (result.message.empty()) {
    std::ostringstream m;
    const bool c4 = options.continuity == TransferTrajectory::Continuity::kC4;
    m << (converting ? (result.improved ? "C^4" : "no C^4 transfer passes: kept C^3")
                     : (result.improved ? "shorter" : "no shorter transfer"))
      << " with " << extra << " extra control points (" << (c4 ? "C^4, " : "") << problem.iterations
      << (options.solver == ShapeSolver::kSqp ? " SQP" : " SLSQP")
      << " evaluations, constraints backed off by " << problem.back_off << " N";
    if (result.margin_misses > 0) m << "; " << result.margin_misses << " rounds ended outside the margins' room";
    m << ")";
    result.message = m.str();
  }
  return result;
}

}  // namespace

}  // namespace quad_grasp_planner
