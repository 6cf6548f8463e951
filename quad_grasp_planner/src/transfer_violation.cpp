// Rotor-limit violation of a transfer (see min_time_transfer.h): the full check with every local
// maximum refined, the check tracking known peaks, and the dense check of the final plan.
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "quad_grasp_planner/min_time_transfer.h"
#include "search_1d.h"
#include "transfer_sampling.h"

namespace quad_grasp_planner {

using namespace detail;

RotorViolation transferViolation(const VehicleParams& v, const TransferTrajectory& transfer,
                                 const MinTimeTransferOptions& options, std::vector<ViolationPeak>* peaks) {
  if (peaks != nullptr) peaks->clear();
  const StateLimits limits(v, options);
  const int n = gridSize(options), spans = searchSpans(options);
  // Normalised sample grid: n + 1 uniform points, then the left limits at the interior knots.
  std::vector<double> grid(n + spans);
  for (int i = 0; i <= n; ++i) grid[i] = double(i) / n;
  for (int k = 0; k + 1 < spans; ++k) grid[n + 1 + k] = spanEnd(k, spans);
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
    const PointViolation p = pointViolation(v, transfer.evaluateNormalised(grid[i]), limits);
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
    const PointViolation p = pointViolation(v, transfer.evaluateNormalised(x), limits);
    account(p, x);
    if (p.value > peak_value) {
      peak_value = p.value;
      peak.s = x;
    }
    return p.value;
  };
  const int per_span = n / spans;
  for (int span = 0; span < spans; ++span) {
    const int i0 = span * per_span, i1 = (span + 1) * per_span;
    // Value at index i within this span: the left limit at the span's right knot.
    const auto value = [&](int i) { return (i == i1 && span + 1 < spans) ? values[n + 1 + span] : values[i]; };
    for (int i = i0; i <= i1; ++i) {
      double fb = value(i);
      if (fb < -options.refine_margin) continue;
      if ((i > i0 && value(i - 1) > fb) || (i < i1 && value(i + 1) > fb)) continue;
      const double lo = spanStart(span, spans), hi = spanEnd(span, spans);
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
  const int spans = searchSpans(options);
  const StateLimits limits(v, options);
  double worst = -std::numeric_limits<double>::infinity();
  for (ViolationPeak& peak : *peaks) {
    const double lo = spanStart(peak.span, spans), hi = spanEnd(peak.span, spans);
    const auto f = [&](double x) { return pointViolation(v, transfer.evaluateNormalised(x), limits).value; };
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
  return denseTransferViolation(v, transfer, dt, MinTimeTransferOptions());
}

RotorViolation denseTransferViolation(const VehicleParams& v, const TransferTrajectory& transfer,
                                      double dt, const MinTimeTransferOptions& options) {
  const StateLimits limits(v, options);
  RotorViolation worst;
  worst.value = -std::numeric_limits<double>::infinity();
  worst.min_force = std::numeric_limits<double>::infinity();
  worst.max_force = -std::numeric_limits<double>::infinity();
  const int n = std::max(1, static_cast<int>(std::ceil(transfer.duration() / dt)));
  for (int i = 0; i <= n; ++i) {
    const double t = std::min(transfer.duration(), i * dt);
    const PointViolation p = pointViolation(v, transfer.evaluate(t), limits);
    worst.min_force = std::min(worst.min_force, p.min_force);
    worst.max_force = std::max(worst.max_force, p.max_force);
    worst.max_tilt = std::max(worst.max_tilt, p.tilt);
    if (p.value > worst.value) {
      worst.value = p.value;
      worst.time = t;
    }
  }
  return worst;
}

}  // namespace quad_grasp_planner
