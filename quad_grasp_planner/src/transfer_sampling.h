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
  double tilt = 0.0;  // of z_B from vertical [rad]
};

// What a check keeps besides the rotor limits: a tilt limit [rad] (kNoTiltLimit: none) and a floor
// clearance for the body origin and the gripper centre [m] (-inf: none), with the gripper's body-frame offset.
struct StateLimits {
  double max_tilt = kNoTiltLimit;
  double min_height = -std::numeric_limits<double>::infinity();
  Eigen::Vector3d gripper_offset = Eigen::Vector3d::Zero();  // B r_G [m]

  StateLimits() = default;
  StateLimits(const VehicleParams& v, const MinTimeTransferOptions& options)
      : max_tilt(options.max_tilt), min_height(options.min_height), gripper_offset(v.gripperOffsetBody()) {}
};

// The violation at one flat point [N]: the rotor limits', and the tilt's (kTiltWeight per rad over it) and
// the floor's (kFloorWeight per m under it) when `limits` has them.
inline PointViolation pointViolation(const VehicleParams& v, const FlatOutput& flat, const StateLimits& limits = {}) {
  VehicleState state;
  if (flatToState(v, flat, &state) != FlatMapStatus::kOk) {
    return {kSingularViolation, 0.0, 0.0};
  }
  const double lo = state.rotor_forces.minCoeff(), hi = state.rotor_forces.maxCoeff();
  double value = std::max(hi - v.max_rotor_force, v.min_rotor_force - lo);
  const double tilt = std::acos(std::clamp(state.R_W_B(2, 2), -1.0, 1.0));
  if (limits.max_tilt < kNoTiltLimit) value = std::max(value, kTiltWeight * (tilt - limits.max_tilt));
  if (limits.min_height > -std::numeric_limits<double>::infinity()) {
    // (a leg flown holding a payload is planned for its centre of mass: O_B is R c below it)
    const double body = flat.position.z() - state.R_W_B.row(2).dot(v.com_offset);
    const double z = std::min(body, body + state.R_W_B.row(2).dot(limits.gripper_offset));
    value = std::max(value, kFloorWeight * (limits.min_height - z));
  }
  return {value, lo, hi, tilt};
}

// The knot spans of a transfer of the duration search (no extra points) in normalised time: four (five
// for C^4), span k is [k / spans, spanEnd(k)], where spanEnd is the left limit at its right knot (snap,
// hence torque and rotor forces, jump at the interior knots of a C^3 transfer).
inline int searchSpans(const MinTimeTransferOptions& options) {
  return TransferTrajectory::baseSpans(options.continuity);
}
// Uniform samples of a full check: a multiple of the span count, so the knots are samples.
inline int gridSize(const MinTimeTransferOptions& options) {
  const int spans = searchSpans(options);
  return spans * std::max(2, options.samples / spans);
}
inline double spanStart(int span, int spans) { return double(span) / spans; }
inline double spanEnd(int span, int spans) { return double(span + 1) / spans - (span + 1 < spans ? 1e-12 : 0.0); }

// The largest violation over n + 1 uniform samples and the left limits at the interior knots.
inline double sampledViolation(const VehicleParams& v, const TransferTrajectory& transfer, int samples,
                               const StateLimits& limits, int spans) {
  const int n = spans * std::max(1, samples / spans);
  double worst = -std::numeric_limits<double>::infinity();
  const auto at = [&](double s) { return pointViolation(v, transfer.evaluateNormalised(s), limits).value; };
  for (int i = 0; i <= n; ++i) worst = std::max(worst, at(double(i) / n));
  for (int k = 0; k + 1 < spans; ++k) worst = std::max(worst, at(spanEnd(k, spans)));
  return worst;
}

}  // namespace detail
}  // namespace quad_grasp_planner
