// Minimum-time transfer search (thesis Alg. 2, eq. 6.23): see min_time_transfer.h.
#include "quad_grasp_planner/min_time_transfer.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlopt.hpp>
#include <sstream>
#include <vector>

#include "search_1d.h"
#include "transfer_sampling.h"

namespace quad_grasp_planner {

using namespace detail;

namespace {

// The search for the smallest T with g(T) <= 0 (g: the largest rotor-limit violation of the transfer of
// duration T), with its bookkeeping: evaluations, the least violation seen, and peak tracking.
//
// g(T) two ways. full: samples and refinement (transferViolation); it records the peaks that decide g
// there. tracked: only those peaks, re-found for the new T (a lower bound of full). Once a full check
// near the current T has peaks, the walks and the bracketing use tracked values; the answer is then
// confirmed by a full check, and searched again without tracking if a peak the tracking did not see
// decides it (a hidden peak that rises as T shrinks).
class DurationSearch {
 public:
  DurationSearch(const VehicleParams& vehicle, const FlatBoundary& start, const FlatBoundary& end,
                 const MinTimeTransferOptions& options, MinTimeTransferResult* result)
      : vehicle_(vehicle), start_(start), end_(end), options_(options), result_(*result),
        allow_tracking_(options.track_peaks) {}

  double full(double T) {
    ++result_.evaluations;
    trial_.create(start_, end_, T, options_.continuity);
    const double value = transferViolation(vehicle_, trial_, options_, &peaks_).value;
    tracking_ = allow_tracking_ && !peaks_.empty();
    return value;
  }

  void stopTracking() { allow_tracking_ = tracking_ = false; }

  // The smallest feasible T by g from a warm start, or by the scan; -1 when the scan finds none.
  double search(double warm) {
    double T = -1.0;
    if (warm >= lo() && warm <= hi() && walkFrom(warm, &T)) return T;
    return scan();
  }

  // After a scan that found nothing feasible: its least violation as the full check has it. Coarse
  // values are lower bounds, so only points whose bound is below the best full value can hold a smaller
  // one (the smallest bound alone can be a long, wandering transfer whose peaks 8 samples miss).
  void settleBest() {
    std::sort(scan_.begin(), scan_.end(), [](const ScanPoint& a, const ScanPoint& b) { return a.g < b.g; });
    double best = std::numeric_limits<double>::infinity(), at = best_t_;
    for (const ScanPoint& p : scan_) {
      if (p.g >= best) break;
      const double g = p.exact ? p.g : full(p.t);
      if (g < best) best = g, at = p.t;
    }
    if (best < std::numeric_limits<double>::infinity()) best_g_ = best, best_t_ = at;
  }

  double bestDuration() const { return best_t_; }
  double bestViolation() const { return best_g_; }

 private:
  double lo() const { return options_.min_duration; }
  double hi() const { return options_.max_duration; }

  double g(double T) {
    if (!tracking_) return full(T);
    ++result_.evaluations;
    trial_.create(start_, end_, T, options_.continuity);
    return trackedTransferViolation(vehicle_, trial_, options_, &peaks_);
  }

  double bisect(double a, double fa, double b, double fb) {
    return shrinkBracket(a, fa, b, fb, options_.tolerance, [this](double T) { return g(T); });
  }

  // Walks geometrically from `warm` (the previous optimum) to the nearest feasibility boundary; false
  // when none is found nearby.
  bool walkFrom(double warm, double* T) {
    double step = 0.02;
    const double g_warm = full(warm);
    if (g_warm <= 0.0) {
      double feasible = warm, g_feasible = g_warm;
      while (feasible > lo()) {
        const double next = std::max(lo(), feasible * (1.0 - step));
        const double g_next = g(next);
        if (g_next > 0.0) {
          *T = bisect(next, g_next, feasible, g_feasible);
          return true;
        }
        feasible = next;
        g_feasible = g_next;
        step = std::min(0.5, 2.0 * step);
      }
      *T = feasible;
      return true;
    }
    double infeasible = warm, g_infeasible = g_warm;
    for (int i = 0; i < 6 && infeasible < hi(); ++i) {
      const double next = std::min(hi(), infeasible * (1.0 + step));
      const double g_next = g(next);
      if (g_next <= 0.0) {
        *T = bisect(infeasible, g_infeasible, next, g_next);
        return true;
      }
      infeasible = next;
      g_infeasible = g_next;
      step *= 2.0;
    }
    return false;
  }

  // Geometric scan of [T_lo, T_hi]. A coarse check comes first: it is a lower bound, and most scan
  // points are far from feasible. Points it finds near the limit are checked in full.
  double scan() {
    const int n = std::max(4, options_.scan_points);
    const double ratio = std::pow(hi() / lo(), 1.0 / (n - 1));
    std::vector<double> ts(n), gs(n);
    for (int k = 0; k < n; ++k) {
      ts[k] = lo() * std::pow(ratio, k);
      ++result_.evaluations;
      trial_.create(start_, end_, ts[k], options_.continuity);
      gs[k] = sampledViolation(vehicle_, trial_, options_.scan_samples, StateLimits(vehicle_, options_),
                               searchSpans(options_));
      if (gs[k] < options_.refine_margin) gs[k] = full(ts[k]);
      if (gs[k] < best_g_) {
        best_g_ = gs[k];
        best_t_ = ts[k];
      }
      scan_.push_back({ts[k], gs[k], gs[k] < options_.refine_margin});
      if (gs[k] > 0.0) continue;
      // Before accepting the first feasible grid point, probe near-feasible dips below it.
      for (int j = 1; j + 1 < k; ++j) {
        if (!(gs[j] <= gs[j - 1] && gs[j] <= gs[j + 1] && gs[j] < options_.refine_margin)) continue;
        double island = 0.0, g_island = 0.0;
        if (goldenSection(ts[j - 1], ts[j + 1], 16, [this](double T) { return full(T); },
                          [](double, double v) { return v <= 0.0; }, &island, &g_island)) {
          return bisect(ts[j - 1], gs[j - 1], island, g_island);
        }
      }
      return k == 0 ? ts[0] : bisect(ts[k - 1], gs[k - 1], ts[k], gs[k]);
    }
    return -1.0;
  }

  const VehicleParams& vehicle_;
  const FlatBoundary& start_;
  const FlatBoundary& end_;
  const MinTimeTransferOptions& options_;
  MinTimeTransferResult& result_;
  TransferTrajectory trial_;
  std::vector<ViolationPeak> peaks_;
  bool allow_tracking_ = false, tracking_ = false;
  double best_t_ = options_.min_duration, best_g_ = std::numeric_limits<double>::infinity();
  struct ScanPoint {
    double t, g;  // duration, violation
    bool exact;   // g is the full check's (else the coarse lower bound)
  };
  std::vector<ScanPoint> scan_;
};

// Why no duration in [T_lo, T_hi] is feasible: the least violation g found, at T.
std::string infeasibleMessage(const MinTimeTransferOptions& options, double g, double T) {
  std::ostringstream why;
  why << "no feasible transfer duration in [" << options.min_duration << ", " << options.max_duration << "] s: ";
  if (g >= kSingularViolation) {
    why << "every candidate passes a flat-map singularity";
  } else {
    why << "the least violation of the rotor limits is " << g << " N at T = " << T << " s";
  }
  return why.str();
}

}  // namespace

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
  DurationSearch search(vehicle, start, end, options, &result);
  double T = search.search(warm_start);
  double violation = T > 0.0 ? search.full(T) : 0.0;
  // Tracked values are lower bounds, so the bracket can end a hair short of the boundary the full
  // check sees (micro-newtons): step up by the tolerance first. Beyond that a peak the tracking did
  // not see decides: search again without tracking.
  for (double step = options.tolerance; T > 0.0 && violation > 0.0 && step < 8.0 * options.tolerance; step *= 2.0) {
    T = std::min(t_hi, T + step);
    violation = search.full(T);
  }
  if (T > 0.0 && violation > 0.0) {
    search.stopTracking();
    T = search.search(T);
    if (T > 0.0) violation = search.full(T);
  }
  if (T > 0.0) {
    result.feasible = true;
    result.duration = T;
    result.trajectory.create(start, end, T, options.continuity);
    result.violation = violation;
    return result;
  }
  // The scan's least violation: settled by full checks, or (the searches' ranking) the full check at the
  // smallest coarse one.
  double best_t = search.bestDuration(), best_g = search.bestViolation();
  if (options.settle_least_violation) {
    search.settleBest();
    best_t = search.bestDuration();
    best_g = search.bestViolation();
  } else if (best_g >= options.refine_margin && best_g < kSingularViolation) {
    best_g = search.full(best_t);
  }
  result.feasible = false;
  result.duration = best_t;
  result.violation = best_g;
  result.trajectory.create(start, end, best_t, options.continuity);
  result.message = infeasibleMessage(options, best_g, best_t);
  return result;
}

MinTimeTransferResult leastViolatingTransfer(const VehicleParams& vehicle, const FlatBoundary& start,
                                             const FlatBoundary& end, const MinTimeTransferOptions& options) {
  MinTimeTransferResult result;
  const double t_lo = options.min_duration, t_hi = options.max_duration;
  if (!(t_lo > 0.0) || !(t_hi > t_lo) || !start.allFinite() || !end.allFinite()) {
    result.message = "invalid transfer duration range or boundary condition";
    return result;
  }
  TransferTrajectory trial;
  double best_t = t_lo, best_g = std::numeric_limits<double>::infinity();
  const auto g = [&](double T) {
    ++result.evaluations;
    trial.create(start, end, T, options.continuity);
    const double value = transferViolation(vehicle, trial, options).value;
    if (value < best_g) best_g = value, best_t = T;
    return value;
  };
  const int n = std::max(4, options.scan_points);
  const double ratio = std::pow(t_hi / t_lo, 1.0 / (n - 1));
  for (int k = 0; k < n; ++k) g(t_lo * std::pow(ratio, k));
  const double around = best_t;
  double unused_t = 0.0, unused_g = 0.0;
  goldenSection(std::max(t_lo, around / ratio), std::min(t_hi, around * ratio), 20, g,
                [](double, double) { return false; }, &unused_t, &unused_g);
  result.duration = best_t;
  result.violation = best_g;
  result.feasible = best_g <= 0.0;
  result.trajectory.create(start, end, best_t, options.continuity);
  if (!result.feasible) result.message = infeasibleMessage(options, best_g, best_t);
  return result;
}

MinTimeTransferResult repairTransfer(const VehicleParams& vehicle, const FlatBoundary& start,
                                     const FlatBoundary& end, const MinTimeTransferOptions& options,
                                     const MinTimeTransferResult& found, double dt) {
  if (!found.feasible) return found;
  MinTimeTransferResult result = found;
  TransferTrajectory trial;
  // The shape is kept: a transfer with extra control points is lengthened with the same points, knots
  // and continuity.
  const TransferTrajectory& shape = found.trajectory;
  const auto rebuild = [&](double T, TransferTrajectory* t) {
    t->create(start, end, T, shape.interiorPoints(), shape.interiorYaw(), shape.spanWidths(), shape.continuity());
  };
  const auto dense = [&](double T) {
    ++result.evaluations;
    rebuild(T, &trial);
    return denseTransferViolation(vehicle, trial, dt, options).value;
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
  rebuild(feasible, &result.trajectory);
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
