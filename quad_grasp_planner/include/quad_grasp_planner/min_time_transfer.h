// Minimum-time transfer between two flat boundary sets under rotor-force limits (thesis section 6.5,
// Alg. 2, problem 6.23; section 6.6 on why feasibility is not monotone in T).
//
// The constraint is g(T) = max over t in [0, T] and rotors i of max(F_i(t) - F_max, F_min - F_i(t))
// <= 0. g is evaluated on a fixed normalised grid (plus the left limits at the interior knots, where
// the snap of a degree-4 spline jumps) and every local maximum within a margin of the limit is refined
// by golden-section search, so a peak between samples cannot slip through. The smallest feasible T is
// found by a geometric scan (with golden-section probes of near-feasible dips, the "islands" of
// section 6.6), then bisection of the first infeasible -> feasible bracket. A warm start walks from a
// previous T instead of scanning.
#pragma once

#include <limits>
#include <string>
#include <vector>

#include "quad_grasp_planner/transfer.h"
#include "quad_grasp_planner/vehicle_params.h"

namespace quad_grasp_planner {

// A tilt limit's violation in the rotor limits' unit: kTiltWeight * (tilt - max_tilt) [N].
constexpr double kTiltWeight = 10.0;  // [N/rad]
constexpr double kNoTiltLimit = 4.0;  // [rad], above any tilt: no limit
// The floor clearance's violation in the same unit: kFloorWeight * (min_height - lowest z) [N].
constexpr double kFloorWeight = 10.0;  // [N/m]

struct MinTimeTransferOptions {
  double min_duration = 0.05;  // T_lo [s]
  double max_duration = 30.0;  // T_hi [s]
  int scan_points = 40;        // geometric scan of [T_lo, T_hi]
  int scan_samples = 8;        // uniform samples of the scan's first, coarse check of each point
  double tolerance = 1e-4;     // bracket width at which bisection stops [s]
  int samples = 40;            // uniform samples of g on a transfer (plus knot limits)
  double refine_margin = 0.2;  // local maxima within this of the limit are refined [N]
  bool track_peaks = true;     // walks and brackets check only the peaks of the last full check
  // The tilt limit (z_B from vertical) every check keeps with the rotor limits [rad]; GraspPlanner sets
  // its own (PlannerOptions::shape.max_tilt). kNoTiltLimit: none.
  double max_tilt = kNoTiltLimit;
  // The floor clearance every check keeps [m]: the body origin and the gripper centre at least this high
  // (kFloorWeight per m under it counts as violation). -inf: none. GraspPlanner sets its min_height.
  double min_height = -std::numeric_limits<double>::infinity();
  // When no duration is feasible: the least violation of the scan by full checks (of the points whose
  // coarse check, a lower bound, could beat the best full one), true; or the full check at the smallest
  // coarse check, false: what the global and local searches rank infeasible closures by (ranking them by
  // the settled one made their plans longer: 6.646 -> 6.682 s in the optimality benchmark). Fixed mode
  // and MODE_TRANSFER settle it: there it picks the winding, where a restoration starts, and the message.
  bool settle_least_violation = false;
  // Of the transfers searched: the thesis' (C^3), or C^4 ones (transfer.h; GraspPlanner sets
  // PlannerOptions::shape.continuity). T is the only free variable either way.
  TransferTrajectory::Continuity continuity = TransferTrajectory::Continuity::kC3;
};

// Worst rotor-limit violation along a transfer [N] (<= 0: feasible) and where it occurs.
struct RotorViolation {
  double value = 0.0;     // [N]; kSingularViolation when the flat map is singular somewhere
  double time = 0.0;      // [s]
  double min_force = 0.0;  // over the samples [N]
  double max_force = 0.0;  // [N]
  double max_tilt = 0.0;   // the largest tilt (z_B from vertical) over the samples [rad] (dense check only)
};
constexpr double kSingularViolation = 1e3;  // [N]

// A local maximum of the violation along a transfer that came within refine_margin of the limit.
struct ViolationPeak {
  double s = 0.0;  // normalised time t / T of its best point
  int span = 0;    // knot span (0..3, or 0..4 for C^4) it lies in: forces may jump at the knots
};

// g(T) for one transfer with the sampling and refinement described above; `peaks` (optional) gets
// the refined local maxima.
RotorViolation transferViolation(const VehicleParams& vehicle, const TransferTrajectory& transfer,
                                 const MinTimeTransferOptions& options,
                                 std::vector<ViolationPeak>* peaks = nullptr);

// The violation at given peaks only, each re-found within half a grid spacing (3-4 samples a peak)
// and moved to its new best point: what g(T) becomes for a nearby T while the same peaks decide it.
// Every value is a sample, so this is a lower bound of the true maximum: > 0 proves infeasibility,
// <= 0 proves nothing (the search confirms its answer with transferViolation). -inf without peaks.
double trackedTransferViolation(const VehicleParams& vehicle, const TransferTrajectory& transfer,
                                const MinTimeTransferOptions& options, std::vector<ViolationPeak>* peaks);

// Independent dense check: the violation at every multiple of dt (and both ends), no refinement; the
// rotor limits alone, or with the tilt limit and floor clearance of `options` (as the searches keep them).
RotorViolation denseTransferViolation(const VehicleParams& vehicle, const TransferTrajectory& transfer,
                                      double dt);
RotorViolation denseTransferViolation(const VehicleParams& vehicle, const TransferTrajectory& transfer,
                                      double dt, const MinTimeTransferOptions& options);

struct MinTimeTransferResult {
  bool feasible = false;
  double duration = 0.0;    // the minimum feasible T, or the least-violating T when infeasible [s]
  double violation = 0.0;   // g at duration [N]
  int evaluations = 0;      // how many g(T) were computed
  std::string message;      // why not, when infeasible
  TransferTrajectory trajectory;
};

// warm_start > 0: start the search from that duration (a previous optimum) instead of scanning.
MinTimeTransferResult minTimeTransfer(const VehicleParams& vehicle, const FlatBoundary& start,
                                      const FlatBoundary& end, const MinTimeTransferOptions& options,
                                      double warm_start = 0.0);

// The least-violating duration in [T_lo, T_hi] by full checks: a geometric scan of scan_points durations,
// then a golden-section search between the best one's neighbours. For a transfer no duration
// makes feasible, where a search goes on from it (the shape optimisation) and for what its message says:
// without settle_least_violation minTimeTransfer keeps the duration of the scan's smallest coarse check, a
// lower bound that a long, wandering transfer can make small while its true violation is large. Feasible
// when the best is.
MinTimeTransferResult leastViolatingTransfer(const VehicleParams& vehicle, const FlatBoundary& start,
                                             const FlatBoundary& end, const MinTimeTransferOptions& options);

// The thesis' own transfer search (section 7, eq. 7.2), kept as the benchmark's reference: Nelder-Mead
// on T minimising g(T)^2 with g sampled every dt (10 ms in the thesis), started from T0 = |r_1 - r_2| / v
// with v = 1 m/s, no refinement, no warm start. Feasible when g(T) <= tolerance.
MinTimeTransferResult thesisMinTimeTransfer(const VehicleParams& vehicle, const FlatBoundary& start,
                                            const FlatBoundary& end, const MinTimeTransferOptions& options,
                                            double dt = 0.01, double tolerance = 1e-3);

// Makes a found transfer pass the dense check at dt: returns `found` when it does, else the smallest
// longer duration that does (stepping up from found.duration, then bracketing with the dense check).
// Either way the result's violation is the dense check's, at its duration.
// The fast search samples g; a narrow peak between its samples is rare but possible, and this is the
// guarantee that a returned plan never exceeds the limits at the control rate.
// The dense check keeps the tilt limit and floor clearance of `options` too.
MinTimeTransferResult repairTransfer(const VehicleParams& vehicle, const FlatBoundary& start,
                                     const FlatBoundary& end, const MinTimeTransferOptions& options,
                                     const MinTimeTransferResult& found, double dt);

}  // namespace quad_grasp_planner
