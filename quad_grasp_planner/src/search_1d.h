// One-dimensional search routines of the min-time transfer search (thesis Alg. 2): golden-section
// search with an early stop, and the Illinois regula falsi that shrinks a feasibility bracket.
// Internal to the planner library.
#pragma once

#include <algorithm>
#include <cmath>

namespace quad_grasp_planner {
namespace detail {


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

}  // namespace detail
}  // namespace quad_grasp_planner
