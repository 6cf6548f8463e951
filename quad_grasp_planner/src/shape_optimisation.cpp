// Transfers with extra control points, placed by SLSQP: see shape_optimisation.h.
#include "quad_grasp_planner/shape_optimisation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <nlopt.hpp>
#include <sstream>
#include <vector>


namespace quad_grasp_planner {
namespace {

using Interior = TransferTrajectory::InteriorPoints;
constexpr int kPerSample = 9;  // 4 upper, 4 lower rotor limits, tilt

// The samples of the constraint: per span `per_span` uniform points, the left limit at each interior
// knot, and the end.
std::vector<double> sampleGrid(int spans, int per_span) {
  std::vector<double> s;
  for (int k = 0; k < spans; ++k) {
    for (int i = 0; i < per_span; ++i) s.push_back((k + double(i) / per_span) / spans);
    if (k + 1 < spans) s.push_back(double(k + 1) / spans - 1e-12);
  }
  s.push_back(1.0);
  return s;
}

struct Problem {
  const VehicleParams* vehicle;
  const FlatBoundary *start, *end;
  int extra;
  std::vector<double> grid;
  double cos_max_tilt;
  double back_off = 0.0;  // the constraints hold this far inside the limits [N]
  TransferTrajectory trial;
  int iterations = 0;

  void build(const double* z) {
    Interior p(extra, 3);
    for (int i = 0; i < extra; ++i) p.row(i) = Eigen::Vector3d(z[1 + 3 * i], z[2 + 3 * i], z[3 + 3 * i]).transpose();
    trial.create(*start, *end, z[0], p);
  }

  // The constraint values c <= 0 at every sample, [N] (the tilt's in units of 10 N per unit of cos).
  void constraints(const double* z, double* c) {
    build(z);
    for (size_t j = 0; j < grid.size(); ++j) {
      VehicleState state;
      double* out = c + kPerSample * j;
      if (flatToState(*vehicle, trial.evaluateNormalised(grid[j]), &state) != FlatMapStatus::kOk) {
        std::fill(out, out + kPerSample, kSingularViolation);
        continue;
      }
      for (int i = 0; i < 4; ++i) {
        out[i] = state.rotor_forces[i] - vehicle->max_rotor_force + back_off;
        out[4 + i] = vehicle->min_rotor_force - state.rotor_forces[i] + back_off;
      }
      out[8] = 10.0 * (cos_max_tilt - state.R_W_B(2, 2)) + back_off;
    }
  }
};

double denseViolation(const VehicleParams& vehicle, const TransferTrajectory& t, double dt, double max_tilt) {
  const double rotor = denseTransferViolation(vehicle, t, dt).value;
  return std::max(rotor, max_tilt < M_PI ? 10.0 * (maxTransferTilt(vehicle, t, dt) - max_tilt) : -1.0);
}

ShapeResult optimiseFrom(const VehicleParams& vehicle, const FlatBoundary& start, const FlatBoundary& end,
                         const TransferTrajectory& initial, const ShapeOptions& options, double dt);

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
  if (extra == 0) {
    result.message = "no extra control points";
    return result;
  }
  // Continuation: half as many points first (down to 2); the answer, refitted, is the starting point.
  if (extra > 2) {
    ShapeOptions coarse = options;
    coarse.extra_control_points = extra / 2;
    coarse.time_budget = 0.5 * options.time_budget;
    const ShapeResult first = optimiseTransferShape(vehicle, start, end, initial, coarse, dt);
    if (first.improved) {
      ShapeOptions fine = options;
      fine.time_budget = options.time_budget - 0.5 * options.time_budget;
      ShapeResult refined = optimiseFrom(vehicle, start, end, first.trajectory, fine, dt);
      refined.iterations += first.iterations;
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
  Problem problem{&vehicle, &start, &end, extra, {}, std::cos(std::min(options.max_tilt, M_PI)), 0.0, {}, 0};
  problem.grid = sampleGrid(TransferTrajectory::kPositionSpans + extra, std::max(2, options.samples_per_span));
  const TransferTrajectory fitted = initial.withExtraPoints(extra);
  const int n = 1 + 3 * extra;
  std::vector<double> z(n);
  z[0] = 1.05 * initial.duration();  // the fitted shape is not quite the initial one: start with room
  for (int i = 0; i < extra; ++i) {
    for (int a = 0; a < 3; ++a) z[1 + 3 * i + a] = fitted.interiorPoints()(i, a);
  }
  const unsigned m = static_cast<unsigned>(kPerSample * problem.grid.size());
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
      [](unsigned m, double* c, unsigned n, const double* x, double* grad, void* data) {
        Problem& p = *static_cast<Problem*>(data);
        ++p.iterations;
        p.constraints(x, c);
        if (grad == nullptr) return;
        std::vector<double> xh(x, x + n), ch(m);
        for (unsigned j = 0; j < n; ++j) {
          const double h = 1e-7 * std::max(1.0, std::abs(x[j]));
          xh[j] = x[j] + h;
          p.constraints(xh.data(), ch.data());
          xh[j] = x[j];
          for (unsigned r = 0; r < m; ++r) grad[r * n + j] = (ch[r] - c[r]) / h;
        }
      },
      &problem, std::vector<double>(m, 1e-6));
  std::vector<double> lower(n, -HUGE_VAL), upper(n, HUGE_VAL);
  lower[0] = 0.05;
  // From a feasible start the answer is shorter; from an infeasible one it may have to be longer.
  upper[0] = result.violation <= 0.0 ? 1.1 * initial.duration() : std::max(3.0 * initial.duration(), 30.0);
  opt.set_lower_bounds(lower);
  opt.set_upper_bounds(upper);
  opt.set_xtol_rel(options.tolerance);
  opt.set_maxeval(options.max_iterations);
  // Samples miss what happens between them: a solution the dense check refuses is solved again, from
  // where it ended, with the constraints backed off by twice what the check found.
  const auto started = std::chrono::steady_clock::now();
  const auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count(); };
  problem.back_off = 0.01;
  for (int round = 0; round < 12 && elapsed() < options.time_budget; ++round) {
    opt.set_maxtime(std::max(1e-3, options.time_budget - elapsed()));
    double T = z[0];
    try {
      opt.optimize(z, T);
    } catch (const std::exception& e) {
      result.message = std::string("SLSQP: ") + e.what();  // z holds the last iterate
    }
    problem.build(z.data());
    const double g = denseViolation(vehicle, problem.trial, dt, options.max_tilt);
    if (g <= 0.0) {
      // SLSQP often stops on a small step well before a local optimum: go on from there while it gains.
      // From an infeasible start, any feasible answer is a gain.
      const bool restored = result.violation > 0.0;
      const bool gained = restored || problem.trial.duration() < result.trajectory.duration() * (1.0 - 1e-3);
      if (restored || problem.trial.duration() < result.trajectory.duration() - 1e-6) {
        result.trajectory = problem.trial;
        result.violation = g;
        result.improved = true;
      }
      if (!gained) break;
      continue;
    }
    problem.back_off += 2.0 * g;
  }
  result.iterations = problem.iterations;
  if (result.message.empty()) {
    std::ostringstream m;
    m << (result.improved ? "shorter" : "no shorter transfer") << " with " << extra << " extra control points ("
      << problem.iterations << " SLSQP evaluations, constraints backed off by " << problem.back_off << " N)";
    result.message = m.str();
  }
  return result;
}

}  // namespace

}  // namespace quad_grasp_planner
