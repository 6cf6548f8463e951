#include "quad_bringup/grasp_metrics.h"

#include <algorithm>
#include <cmath>

namespace quad_bringup {

double rmsError(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b) {
  const size_t n = std::min(a.size(), b.size());
  if (n == 0) return 0.0;
  double sum = 0.0;
  for (size_t i = 0; i < n; ++i) sum += (a[i] - b[i]).squaredNorm();
  return std::sqrt(sum / n);
}

bool interpolate(const std::vector<TimedPoint>& s, double t, Eigen::Vector3d* out) {
  if (s.empty() || t < s.front().t || t > s.back().t) return false;
  const auto hi = std::lower_bound(s.begin(), s.end(), t,
                                   [](const TimedPoint& p, double x) { return p.t < x; });
  if (hi == s.begin()) {
    *out = hi->value;
    return true;
  }
  const auto lo = hi - 1;
  const double span = hi->t - lo->t;
  const double w = span > 0.0 ? (t - lo->t) / span : 0.0;
  *out = (1.0 - w) * lo->value + w * hi->value;
  return true;
}

double maxErrorInWindow(const std::vector<TimedPoint>& a, const std::vector<TimedPoint>& b, double t0,
                        double t1) {
  double worst = -1.0;
  for (const TimedPoint& p : a) {
    if (p.t < t0 || p.t > t1) continue;
    Eigen::Vector3d other;
    if (!interpolate(b, p.t, &other)) continue;
    worst = std::max(worst, (p.value - other).norm());
  }
  return worst;
}

}  // namespace quad_bringup
