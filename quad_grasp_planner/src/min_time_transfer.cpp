// Minimum-time transfer search (thesis Alg. 2, eq. 6.23): see min_time_transfer.h.
#include "quad_grasp_planner/min_time_transfer.h"

#include <algorithm>
#include <cmath>
#include <nlopt.hpp>
#include <sstream>
#include <vector>

namespace quad_grasp_planner {
namespace {

constexpr double kGoldenRatio = 0.6180339887498949;

// Golden-section search for the minimum of f on [a, b] (pass -f for a maximum). Stops early when
// stop(x, f(x)) is true for an evaluated point, which it then returns through *stopped_at.
template <typename F, typename Stop>
bool goldenSection(double a, double b, int iterations, F f, Stop stop, double* stopped_at, double* f_stopped) {
  double x1 = b - kGoldenRatio * (b - a), x2 = a + kGoldenRatio * (b - a);
  double f1 = f(x1), f2 = f(x2);
  for (int it = 0; it < iterations; ++it) {
    for (const auto& [x, fx] : {std::pair<double, double>{x1, f1}, {x2, f2}}) {
      if (stop(x, fx)) {
        *stopped_at = x;
        *f_stopped = fx;
        return true;
      }
    }
    if (f1 < f2) {
      b = x2;
      x2 = x1;
      f2 = f1;
      x1 = b - kGoldenRatio * (b - a);
      f1 = f(x1);
    } else {
      a = x1;
      x1 = x2;
      f1 = f2;
      x2 = a + kGoldenRatio * (b - a);
      f2 = f(x2);
    }
  }
  return false;
}

struct PointViolation {
  double value;
  double min_force;
  double max_force;
};

PointViolation pointViolation(const VehicleParams& v, const FlatOutput& flat) {
  VehicleState state;
  if (flatToState(v, flat, &state) != FlatMapStatus::kOk) {
    return {kSingularViolation, 0.0, 0.0};
  }
  const double lo = state.rotor_forces.minCoeff(), hi = state.rotor_forces.maxCoeff();
  return {std::max(hi - v.max_rotor_force, v.min_rotor_force - lo), lo, hi};
}

// The four knot spans of a transfer in normalised time: span k is [k / 4, spanEnd(k)], where spanEnd is
// the left limit at its right knot (snap, hence torque and rotor forces, jump at the interior knots).
constexpr int kSpans = TransferTrajectory::kPositionSpans;
// Uniform samples of a full check: a multiple of the span count, so the knots are samples.
int gridSize(const MinTimeTransferOptions& options) { return kSpans * std::max(2, options.samples / kSpans); }
double spanStart(int span) { return double(span) / kSpans; }
double spanEnd(int span) { return double(span + 1) / kSpans - (span + 1 < kSpans ? 1e-12 : 0.0); }

// Shrinks an (infeasible a, feasible b) bracket of g down to `tolerance` and returns its feasible end
// (and g there through *g_end): regula falsi with the Illinois modification (g is continuous in T),
// bisection when g is flat or saturated by a singularity.
template <typename G>
double shrinkBracket(double a, double fa, double b, double fb, double tolerance, G g, double* g_end = nullptr) {
  int side = 0;
  for (int it = 0; it < 60 && b - a > tolerance; ++it) {
    double c = 0.5 * (a + b);
    if (fa < kSingularViolation && fb < kSingularViolation && fa - fb > 1e-12) {
      c = b - fb * (b - a) / (fb - fa);
      const double guard = 0.5 * tolerance;
      c = std::clamp(c, a + guard, b - guard);
    }
    const double fc = g(c);
    if (fc <= 0.0) {
      b = c;
      fb = fc;
      if (side == -1) fa *= 0.5;
      side = -1;
    } else {
      a = c;
      fa = fc;
      if (side == 1) fb *= 0.5;
      side = 1;
    }
  }
  if (g_end != nullptr) *g_end = fb;
  return b;
}

// The largest violation over n + 1 uniform samples and the left limits at the interior knots.
double sampledViolation(const VehicleParams& v, const TransferTrajectory& transfer, int samples) {
  const int n = kSpans * std::max(1, samples / kSpans);
  double worst = -std::numeric_limits<double>::infinity();
  for (int i = 0; i <= n; ++i) worst = std::max(worst, pointViolation(v, transfer.evaluateNormalised(double(i) / n)).value);
  for (int k = 0; k + 1 < kSpans; ++k) worst = std::max(worst, pointViolation(v, transfer.evaluateNormalised(spanEnd(k))).value);
  return worst;
}

}  // namespace

RotorViolation transferViolation(const VehicleParams& v, const TransferTrajectory& transfer,
                                 const MinTimeTransferOptions& options, std::vector<ViolationPeak>* peaks) {
  if (peaks != nullptr) peaks->clear();
  const int n = gridSize(options);
  // Normalised sample grid: n + 1 uniform points, then the left limits at the three interior knots.
  std::vector<double> grid(n + kSpans);
  for (int i = 0; i <= n; ++i) grid[i] = double(i) / n;
  for (int k = 0; k + 1 < kSpans; ++k) grid[n + 1 + k] = spanEnd(k);
  std::vector<double> values(grid.size());
  RotorViolation worst;
  worst.value = -std::numeric_limits<double>::infinity();
  worst.min_force = std::numeric_limits<double>::infinity();
  worst.max_force = -std::numeric_limits<double>::infinity();
  const auto account = [&](const PointViolation& p, double s) {
    worst.min_force = std::min(worst.min_force, p.min_force);
    worst.max_force = std::max(worst.max_force, p.max_force);
    if (p.value > worst.value) {
      worst.value = p.value;
      worst.time = s * transfer.duration();
    }
  };
  for (size_t i = 0; i < grid.size(); ++i) {
    const PointViolation p = pointViolation(v, transfer.evaluateNormalised(grid[i]));
    values[i] = p.value;
    account(p, grid[i]);
  }
  if (worst.value >= kSingularViolation) return worst;
  // Refine, knot span by knot span (forces may jump at the knots), every local maximum of the samples
  // that comes close to the limit: safeguarded parabolic steps inside its bracket, or golden-section
  // search when the maximum sits at a span end. A peak between samples cannot hide from this.
  ViolationPeak peak;  // the one being refined: its best point so far
  double peak_value = 0.0;
  const auto f = [&](double x) {
    const PointViolation p = pointViolation(v, transfer.evaluateNormalised(x));
    account(p, x);
    if (p.value > peak_value) {
      peak_value = p.value;
      peak.s = x;
    }
    return p.value;
  };
  const int per_span = n / kSpans;
  for (int span = 0; span < kSpans; ++span) {
    const int i0 = span * per_span, i1 = (span + 1) * per_span;
    // Value at index i within this span: the left limit at the span's right knot.
    const auto value = [&](int i) { return (i == i1 && span + 1 < kSpans) ? values[n + 1 + span] : values[i]; };
    for (int i = i0; i <= i1; ++i) {
      double fb = value(i);
      if (fb < -options.refine_margin) continue;
      if ((i > i0 && value(i - 1) > fb) || (i < i1 && value(i + 1) > fb)) continue;
      const double lo = spanStart(span), hi = spanEnd(span);
      peak = {i == i1 ? hi : double(i) / n, span};
      peak_value = fb;
      struct Record {  // hands the refined peak to the caller however this candidate ends
        std::vector<ViolationPeak>* out;
        const ViolationPeak& p;
        ~Record() {
          if (out != nullptr) out->push_back(p);
        }
      } record{peaks, peak};
      if (i == i0 || i == i1) {
        // Maximum at a span end: the parabola through it and its two inner neighbours tells whether
        // a hump lies between the end and the first neighbour; refine only then.
        const int d = i == i0 ? 1 : -1;
        if (i + 2 * d < i0 || i + 2 * d > i1) continue;
        const double y0 = fb, y1 = value(i + d), y2 = value(i + 2 * d);
        const double curvature = y0 - 2.0 * y1 + y2;
        if (!(curvature < 0.0)) continue;
        const double vertex = 0.5 * (3.0 * y0 - 4.0 * y1 + y2) / curvature;  // in samples from the end
        if (!(vertex > 0.0 && vertex < 1.0)) continue;
        double unused_x, unused_f;
        goldenSection(i == i0 ? lo : double(i - 1) / n, i == i0 ? double(i + 1) / n : hi, 8,
                      [&](double x) { return -f(x); }, [](double, double) { return false; }, &unused_x, &unused_f);
        continue;
      }
      double a = double(i - 1) / n, b = double(i) / n, c = double(i + 1) / n;
      double fa = value(i - 1), fc = value(i + 1);
      for (int it = 0; it < 4; ++it) {
        const double den = (b - a) * (fb - fc) - (b - c) * (fb - fa);
        if (!(std::abs(den) > 1e-300)) break;
        double x = b - 0.5 * ((b - a) * (b - a) * (fb - fc) - (b - c) * (b - c) * (fb - fa)) / den;
        x = std::clamp(x, a + 1e-3 * (c - a), c - 1e-3 * (c - a));
        if (std::abs(x - b) < 1e-10) break;
        const double fx = f(x);
        if (fx >= fb) {  // new best: it becomes the centre of a smaller bracket
          (x < b ? c : a) = b;
          (x < b ? fc : fa) = fb;
          b = x;
          fb = fx;
        } else {
          (x < b ? a : c) = x;
          (x < b ? fa : fc) = fx;
        }
      }
    }
  }
  return worst;
}

double trackedTransferViolation(const VehicleParams& v, const TransferTrajectory& transfer,
                                const MinTimeTransferOptions& options, std::vector<ViolationPeak>* peaks) {
  const double h = 0.5 / gridSize(options);  // half the grid spacing
  double worst = -std::numeric_limits<double>::infinity();
  for (ViolationPeak& peak : *peaks) {
    const double lo = spanStart(peak.span), hi = spanEnd(peak.span);
    const auto f = [&](double x) { return pointViolation(v, transfer.evaluateNormalised(x)).value; };
    double a = std::max(lo, peak.s - h), b = std::clamp(peak.s, lo, hi), c = std::min(hi, peak.s + h);
    double fa = f(a), fb = f(b), fc = f(c);
    double best = b, f_best = fb;
    if (fa > f_best) best = a, f_best = fa;
    if (fc > f_best) best = c, f_best = fc;
    // One parabolic step when the peak is still inside the bracket (it moves a little with T).
    const double den = (b - a) * (fb - fc) - (b - c) * (fb - fa);
    if (best == b && a < b && b < c && std::abs(den) > 1e-300) {
      const double x = std::clamp(b - 0.5 * ((b - a) * (b - a) * (fb - fc) - (b - c) * (b - c) * (fb - fa)) / den, a, c);
      const double fx = f(x);
      if (fx > f_best) best = x, f_best = fx;
    }
    peak.s = best;
    worst = std::max(worst, f_best);
  }
  return worst;
}

RotorViolation denseTransferViolation(const VehicleParams& v, const TransferTrajectory& transfer,
                                      double dt) {
  RotorViolation worst;
  worst.value = -std::numeric_limits<double>::infinity();
  worst.min_force = std::numeric_limits<double>::infinity();
  worst.max_force = -std::numeric_limits<double>::infinity();
  const int n = std::max(1, static_cast<int>(std::ceil(transfer.duration() / dt)));
  for (int i = 0; i <= n; ++i) {
    const double t = std::min(transfer.duration(), i * dt);
    const PointViolation p = pointViolation(v, transfer.evaluate(t));
    worst.min_force = std::min(worst.min_force, p.min_force);
    worst.max_force = std::max(worst.max_force, p.max_force);
    if (p.value > worst.value) {
      worst.value = p.value;
      worst.time = t;
    }
  }
  return worst;
}

MinTimeTransferResult minTimeTransfer(const VehicleParams& vehicle, const FlatBoundary& start,
                                      const FlatBoundary& end, const MinTimeTransferOptions& options,
                                      double warm_start) {
  MinTimeTransferResult result;
  const double t_lo = options.min_duration, t_hi = options.max_duration;
  if (!(t_lo > 0.0) || !(t_hi > t_lo)) {
    result.message = "invalid transfer duration range";
    return result;
  }
  if (!start.allFinite() || !end.allFinite()) {
    result.message = "non-finite transfer boundary condition";
    return result;
  }
  TransferTrajectory trial;
  // g(T) two ways. full: samples and refinement (transferViolation); it records the peaks that decide
  // g there. tracked: only those peaks, re-found for the new T (a lower bound of full). Once a full
  // check near the current T has peaks, the walks and the bracketing use tracked values; the answer
  // is then confirmed by a full check, and searched again without tracking if a peak the tracking did
  // not see decides it (a hidden peak that rises as T shrinks).
  std::vector<ViolationPeak> peaks;
  bool allow_tracking = options.track_peaks, tracking = false;
  const auto full = [&](double T) {
    ++result.evaluations;
    trial.create(start, end, T);
    const double value = transferViolation(vehicle, trial, options, &peaks).value;
    tracking = allow_tracking && !peaks.empty();
    return value;
  };
  const auto g = [&](double T) {
    if (!tracking) return full(T);
    ++result.evaluations;
    trial.create(start, end, T);
    return trackedTransferViolation(vehicle, trial, options, &peaks);
  };
  const auto bisect = [&](double a, double fa, double b, double fb) {
    return shrinkBracket(a, fa, b, fb, options.tolerance, g);
  };

  double best_t = t_lo, best_g = std::numeric_limits<double>::infinity();
  // The smallest feasible T by g from a warm start, or by the scan; -1 when the scan finds none.
  const auto search = [&](double warm) {
    // Warm start: walk geometrically from the previous optimum to the nearest feasibility boundary.
    if (warm >= t_lo && warm <= t_hi) {
      double step = 0.02;
      const double g_warm = full(warm);
      if (g_warm <= 0.0) {
        double feasible = warm, g_feasible = g_warm;
        while (feasible > t_lo) {
          const double next = std::max(t_lo, feasible * (1.0 - step));
          const double g_next = g(next);
          if (g_next > 0.0) return bisect(next, g_next, feasible, g_feasible);
          feasible = next;
          g_feasible = g_next;
          step = std::min(0.5, 2.0 * step);
        }
        return feasible;
      }
      double infeasible = warm, g_infeasible = g_warm;
      for (int i = 0; i < 6 && infeasible < t_hi; ++i) {
        const double next = std::min(t_hi, infeasible * (1.0 + step));
        const double g_next = g(next);
        if (g_next <= 0.0) return bisect(infeasible, g_infeasible, next, g_next);
        infeasible = next;
        g_infeasible = g_next;
        step *= 2.0;
      }
      // Not found nearby: fall through to the full scan.
    }
    // Geometric scan of [T_lo, T_hi]. A coarse check comes first: it is a lower bound, and most
    // scan points are far from feasible. Points it finds near the limit are checked in full.
    const int n = std::max(4, options.scan_points);
    const double ratio = std::pow(t_hi / t_lo, 1.0 / (n - 1));
    std::vector<double> ts(n), gs(n);
    for (int k = 0; k < n; ++k) {
      ts[k] = t_lo * std::pow(ratio, k);
      ++result.evaluations;
      trial.create(start, end, ts[k]);
      gs[k] = sampledViolation(vehicle, trial, options.scan_samples);
      if (gs[k] < options.refine_margin) gs[k] = full(ts[k]);
      if (gs[k] < best_g) {
        best_g = gs[k];
        best_t = ts[k];
      }
      if (gs[k] <= 0.0) {
        // Before accepting the first feasible grid point, probe near-feasible dips below it.
        for (int j = 1; j + 1 < k; ++j) {
          if (!(gs[j] <= gs[j - 1] && gs[j] <= gs[j + 1] && gs[j] < options.refine_margin)) continue;
          double island = 0.0, g_island = 0.0;
          if (goldenSection(ts[j - 1], ts[j + 1], 16, full, [](double, double v) { return v <= 0.0; }, &island,
                            &g_island)) {
            return bisect(ts[j - 1], gs[j - 1], island, g_island);
          }
        }
        return k == 0 ? ts[0] : bisect(ts[k - 1], gs[k - 1], ts[k], gs[k]);
      }
    }
    return -1.0;
  };

  double T = search(warm_start);
  double violation = T > 0.0 ? full(T) : 0.0;
  // Tracked values are lower bounds, so the bracket can end a hair short of the boundary the full
  // check sees (micro-newtons): step up by the tolerance first. Beyond that a peak the tracking did
  // not see decides: search again without tracking.
  for (double step = options.tolerance; T > 0.0 && violation > 0.0 && step < 8.0 * options.tolerance; step *= 2.0) {
    T = std::min(t_hi, T + step);
    violation = full(T);
  }
  if (T > 0.0 && violation > 0.0) {
    allow_tracking = tracking = false;
    T = search(T);
    if (T > 0.0) violation = full(T);
  }
  if (T > 0.0) {
    result.feasible = true;
    result.duration = T;
    result.trajectory.create(start, end, T);
    result.violation = violation;
    return result;
  }
  // The scan's least violation may be a coarse lower bound: report the full check's.
  if (best_g >= options.refine_margin && best_g < kSingularViolation) best_g = full(best_t);
  result.feasible = false;
  result.duration = best_t;
  result.violation = best_g;
  result.trajectory.create(start, end, best_t);
  std::ostringstream why;
  if (best_g >= kSingularViolation) {
    why << "no feasible transfer duration in [" << t_lo << ", " << t_hi
        << "] s: every candidate passes a flat-map singularity";
  } else {
    why << "no feasible transfer duration in [" << t_lo << ", " << t_hi
        << "] s: the least violation of the rotor limits is " << best_g << " N at T = " << best_t << " s";
  }
  result.message = why.str();
  return result;
}

MinTimeTransferResult repairTransfer(const VehicleParams& vehicle, const FlatBoundary& start,
                                     const FlatBoundary& end, const MinTimeTransferOptions& options,
                                     const MinTimeTransferResult& found, double dt) {
  if (!found.feasible) return found;
  MinTimeTransferResult result = found;
  TransferTrajectory trial;
  const auto dense = [&](double T) {
    ++result.evaluations;
    trial.create(start, end, T);
    return denseTransferViolation(vehicle, trial, dt).value;
  };
  const double at_found = dense(found.duration);
  if (at_found <= 0.0) {
    result.violation = at_found;
    return result;
  }
  // What the search missed is nearly always tiny (a peak it placed a hair off, micro- to milli-newtons),
  // so step up by the tolerance first, doubling; then shrink the bracket on the dense values.
  double infeasible = found.duration, g_infeasible = at_found, step = options.tolerance;
  double feasible = 0.0, g_feasible = 0.0;
  while (feasible == 0.0) {
    const double next = infeasible + step;
    if (next > options.max_duration) {
      result.feasible = false;
      result.message = "no duration passes the dense rotor-limit check below the transfer range's end";
      return result;
    }
    const double g_next = dense(next);
    if (g_next <= 0.0) {
      feasible = next;
      g_feasible = g_next;
    } else {
      infeasible = next;
      g_infeasible = g_next;
    }
    step *= 2.0;
  }
  feasible = shrinkBracket(infeasible, g_infeasible, feasible, g_feasible, options.tolerance, dense, &g_feasible);
  result.duration = feasible;
  result.trajectory.create(start, end, feasible);
  result.violation = g_feasible;
  return result;
}

MinTimeTransferResult thesisMinTimeTransfer(const VehicleParams& vehicle, const FlatBoundary& start,
                                            const FlatBoundary& end, const MinTimeTransferOptions& options,
                                            double dt, double tolerance) {
  MinTimeTransferResult result;
  TransferTrajectory trial;
  struct Context {
    const VehicleParams* vehicle;
    const FlatBoundary *start, *end;
    TransferTrajectory* trial;
    double dt;
    int* evaluations;
  } context{&vehicle, &start, &end, &trial, dt, &result.evaluations};
  const auto g = [](Context* c, double T) {
    ++*c->evaluations;
    if (!(T > 0.0) || !c->trial->create(*c->start, *c->end, T)) return HUGE_VAL;
    return denseTransferViolation(*c->vehicle, *c->trial, c->dt).value;
  };
  nlopt::opt opt(nlopt::LN_NELDERMEAD, 1);
  opt.set_lower_bounds(options.min_duration);
  opt.set_upper_bounds(options.max_duration);
  opt.set_xtol_abs(options.tolerance);
  opt.set_maxeval(300);
  struct Objective {
    Context* context;
    decltype(g) violation;
  } objective{&context, g};
  opt.set_min_objective(
      [](const std::vector<double>& x, std::vector<double>&, void* data) {
        auto* o = static_cast<Objective*>(data);
        const double v = o->violation(o->context, x[0]);
        return v * v;  // eq. 7.2 squared
      },
      &objective);
  std::vector<double> x = {std::clamp((end.position - start.position).norm() / 1.0, std::max(0.5, options.min_duration),
                                      options.max_duration)};
  double f = 0.0;
  try {
    opt.optimize(x, f);
  } catch (const std::exception&) {
    // roundoff / forced stop: keep the last point
  }
  result.duration = x[0];
  result.violation = g(&context, x[0]);
  result.feasible = result.violation <= tolerance;
  result.trajectory.create(start, end, result.duration);
  if (!result.feasible) {
    std::ostringstream why;
    why << "thesis search ended at T = " << result.duration << " s with a violation of " << result.violation << " N";
    result.message = why.str();
  }
  return result;
}

}  // namespace quad_grasp_planner
