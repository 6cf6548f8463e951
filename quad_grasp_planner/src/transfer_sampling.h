// How a transfer is checked against the rotor limits: the violation at one flat point, the knot spans
// and the sample grid (the left limits at the interior knots included: forces jump there), and a plain
// sampled check. Internal to the planner library (transfer_violation.cpp, min_time_transfer.cpp).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include "quad_grasp_planner/min_time_transfer.h"

namespace quad_grasp_planner {
namespace detail {

struct PointViolation {
  double value;
  double min_force;
  double max_force;
};

// The violation at one flat point [N]: of the rotor limits, and of the tilt limit (v.max_tilt) at
// kTiltViolationPerRad. z_B is the direction of a + g e3 (flat_map.h), so the tilt needs no more.
inline PointViolation pointViolation(const VehicleParams& v, const FlatOutput& flat) {
  VehicleState state;
  if (flatToState(v, flat, &state) != FlatMapStatus::kOk) {
    return {kSingularViolation, 0.0, 0.0};
  }
  const double lo = state.rotor_forces.minCoeff(), hi = state.rotor_forces.maxCoeff();
  double value = std::max(hi - v.max_rotor_force, v.min_rotor_force - lo);
  if (v.max_tilt < M_PI) {
    const double cos_tilt = state.R_W_B(2, 2);
    if (cos_tilt < std::cos(v.max_tilt)) {
      value = std::max(value, kTiltViolationPerRad * (std::acos(std::clamp(cos_tilt, -1.0, 1.0)) - v.max_tilt));
    }
  }
  return {value, lo, hi};
}

// The limits a transfer is held to: the planning model's, with its tilt limit raised to the tilt of the
// transfer's own boundary states where they tilt more (a planning limit does not refuse what the request
// asks for at its ends; the thrust direction there is fixed by the boundary accelerations, whatever T).
inline VehicleParams transferLimits(const VehicleParams& v, const TransferTrajectory& transfer) {
  VehicleParams limits = v;
  if (v.max_tilt >= M_PI) return limits;
  for (double s : {0.0, 1.0}) {
    const Eigen::Vector3d thrust = transfer.evaluateNormalised(s).acceleration + Eigen::Vector3d(0.0, 0.0, v.gravity);
    const double norm = thrust.norm();
    if (norm > 0.0) limits.max_tilt = std::max(limits.max_tilt, std::acos(std::clamp(thrust.z() / norm, -1.0, 1.0)) + 1e-9);
  }
  return limits;
}

// The four knot spans of a transfer in normalised time: span k is [k / 4, spanEnd(k)], where spanEnd is
// the left limit at its right knot (snap, hence torque and rotor forces, jump at the interior knots).
constexpr int kSpans = TransferTrajectory::kPositionSpans;
// Uniform samples of a full check: a multiple of the span count, so the knots are samples.
inline int gridSize(const MinTimeTransferOptions& options) { return kSpans * std::max(2, options.samples / kSpans); }
inline double spanStart(int span) { return double(span) / kSpans; }
inline double spanEnd(int span) { return double(span + 1) / kSpans - (span + 1 < kSpans ? 1e-12 : 0.0); }

// The largest violation over n + 1 uniform samples and the left limits at the interior knots.
inline double sampledViolation(const VehicleParams& vehicle, const TransferTrajectory& transfer, int samples) {
  const VehicleParams v = transferLimits(vehicle, transfer);
  const int n = kSpans * std::max(1, samples / kSpans);
  double worst = -std::numeric_limits<double>::infinity();
  for (int i = 0; i <= n; ++i) worst = std::max(worst, pointViolation(v, transfer.evaluateNormalised(double(i) / n)).value);
  for (int k = 0; k + 1 < kSpans; ++k) worst = std::max(worst, pointViolation(v, transfer.evaluateNormalised(spanEnd(k))).value);
  return worst;
}

}  // namespace detail
}  // namespace quad_grasp_planner
