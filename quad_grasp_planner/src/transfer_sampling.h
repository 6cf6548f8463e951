// How a transfer is checked against the rotor limits: the violation at one flat point, the knot spans
// and the sample grid (the left limits at the interior knots included: forces jump there), and a plain
// sampled check. Internal to the planner library (transfer_violation.cpp, min_time_transfer.cpp).
#pragma once

#include <algorithm>
#include <limits>

#include "quad_grasp_planner/min_time_transfer.h"

namespace quad_grasp_planner {
namespace detail {

struct PointViolation {
  double value;
  double min_force;
  double max_force;
};

inline PointViolation pointViolation(const VehicleParams& v, const FlatOutput& flat) {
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
inline int gridSize(const MinTimeTransferOptions& options) { return kSpans * std::max(2, options.samples / kSpans); }
inline double spanStart(int span) { return double(span) / kSpans; }
inline double spanEnd(int span) { return double(span + 1) / kSpans - (span + 1 < kSpans ? 1e-12 : 0.0); }

// The largest violation over n + 1 uniform samples and the left limits at the interior knots.
inline double sampledViolation(const VehicleParams& v, const TransferTrajectory& transfer, int samples) {
  const int n = kSpans * std::max(1, samples / kSpans);
  double worst = -std::numeric_limits<double>::infinity();
  for (int i = 0; i <= n; ++i) worst = std::max(worst, pointViolation(v, transfer.evaluateNormalised(double(i) / n)).value);
  for (int k = 0; k + 1 < kSpans; ++k) worst = std::max(worst, pointViolation(v, transfer.evaluateNormalised(spanEnd(k))).value);
  return worst;
}

}  // namespace detail
}  // namespace quad_grasp_planner
