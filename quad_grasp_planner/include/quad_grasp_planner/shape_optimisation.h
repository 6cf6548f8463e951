// The larger search space for transfers (issue #12; the thesis' section 6.7 "direct inputs
// minimisation", made to work): extra interior control points of the position spline and of the yaw
// spline, placed by the optimiser, with the duration, to minimise T subject to the rotor limits and a
// tilt limit.
//
// min T over (T, P_1..P_k, psi_1..psi_j) s.t. F_min <= F_i(t) <= F_max and tilt(t) <= max_tilt at samples
// of every knot span (the left limits at the knots of both splines included: snap and yaw acceleration,
// hence the forces, jump there). SLSQP (NLopt); the constraint Jacobian by the chain rule through the
// spline basis and the flat map (shape_constraints.h). The answer is then held to the dense check: a peak
// between the samples lengthens T, with the shape kept. A start that no duration makes feasible is
// restored first (min T from it, else a minimax of the violation, then min T).
#pragma once

#include <string>

#include "quad_grasp_planner/min_time_transfer.h"
#include "quad_grasp_planner/transfer.h"
#include "quad_grasp_planner/vehicle_params.h"

namespace quad_grasp_planner {

// What places the points: NLopt's SLSQP (the default), or the planner's own SQP, whose QP works with the
// constraint rows near their limit first (doc/optimality.md, "Our own SQP").
enum class ShapeSolver { kSlsqp, kSqp };

struct ShapeOptions {
  int extra_control_points = 0;  // k; 0 = the thesis' transfer, nothing is optimised
  int extra_yaw_points = 0;      // of the yaw, placed with the k of the position (only when k > 0)
  int samples_per_span = 6;      // constraint samples per knot span
  double max_tilt = 1.2;         // [rad]; >= pi: none
  int max_iterations = 150;      // SLSQP evaluations per round (deterministic; the budget is a backstop)
  double time_budget = 1.0;      // wall [s] per transfer
  // Threads that evaluate the constraint samples: 2 splits them with a worker thread of the shaping's own
  // (for a caller that shapes one transfer alone, e.g. a re-plan's departure); the result is the same.
  int evaluation_threads = 1;
  double tolerance = 1e-7;       // relative, on T and the control points
  // Continuation: the points are placed first with this fraction of them (rounded down), and so on down
  // to 2, each answer refitted as the next start. 0.5 halves them (the default); 2/3 takes smaller steps,
  // which finds shorter transfers with 16 or more points (doc/optimality.md, "Many points").
  double continuation = 0.5;
  // The continuation's coarsest level: no level with fewer extra points than this (1: down to the fewest,
  // 2 or 1). The levels below five points are a few milliseconds each of hundreds of evaluations on tiny
  // problems, and the level above them starts as well from the thesis' shape refitted: with C^4 transfers
  // 5 takes 10-20 % off the planning at 14-16 points, the transfers as short (doc/optimality.md, "C^4
  // transfers, measured again").
  int coarsest_points = 1;
  // The SQP's rounds stop when the QP's step predicts a gain of less than this share of T
  // (SqpOptions::predicted_rel; the SLSQP's do not use it). With C^4 transfers at 16 points 3e-4 to 1e-3
  // plans 10-17 % faster and the transfers as short (doc/optimality.md, "C^4 transfers, measured again").
  double stop_gain = 3e-5;
  // Where an answer breaks the limits between the samples, those instants become samples and it is solved
  // again; without (false), every constraint is backed off by twice what the 1 ms check found.
  bool refine_samples = false;
  // A round of SLSQP sees only the constraint rows within this of their limit where it starts [N] (the
  // tilt's in its units, 10 N per unit of cos); <= 0: every row. (SLSQP's only: the SQP's QP checks
  // every row itself.)
  double screen_rows = 0.0;
  // The shaped transfer's sampled constraints keep this much more inside the plan's rotor limits [N]
  // (the tilt's in its units): headroom for the feedback where the shaped transfers ride their limits.
  // Where the transfer's own ends leave less room than that, half of what they leave.
  double margin = 0.0;
  // And this much more per (rad/s)^2 of the body's roll and pitch rate [N s^2/rad^2]: a fast-turning body
  // needs rotor headroom for the controller (doc/optimality.md, "Flying the faster plans").
  double rate_margin = 0.0;
  // The rotors' first-order lag [s]; > 0: the rotor limits bound the command that makes the planned forces
  // through that lag, F + tau dF/dt, instead of F: the plan leaves the controller its margin where the
  // rotors are commanded, and asks no force change faster than the motors make it (0: the forces).
  double motor_lag = 0.0;
  // kC4: C^4 transfers (transfer.h). GraspPlanner then searches C^4 transfers from the start (the
  // duration search's MinTimeTransferOptions::continuity), and shapes them with the extra points. Given
  // a C^3 transfer, the optimisation makes it C^4 (0 extra points: T alone is optimised) and keeps the
  // C^3 one only when no C^4 transfer passes the dense check.
  TransferTrajectory::Continuity continuity = TransferTrajectory::Continuity::kC3;
  ShapeSolver solver = ShapeSolver::kSlsqp;
};

struct ShapeResult {
  bool improved = false;          // dense-feasible, and shorter than the transfer it started from (or
                                  // that one failed the dense check: a restoration)
  TransferTrajectory trajectory;  // the better of the two
  double violation = 0.0;         // its dense-check violation [N] (<= 0)
  int iterations = 0;
  int margin_misses = 0;          // SLSQP rounds that ended within the limits but not the margins' room
  std::string message;
};

// From `initial`, a transfer between `start` and `end`: one that passes the dense check at dt (shorter),
// or one that does not (the least-violating transfer of the thesis' space, when none of its durations
// is feasible: then the extra points may make one feasible). An `initial` with fewer points than asked is
// refitted (through half as many first); one with the asked points and continuity is started from as it is.
ShapeResult optimiseTransferShape(const VehicleParams& vehicle, const FlatBoundary& start, const FlatBoundary& end,
                                  const TransferTrajectory& initial, const ShapeOptions& options, double dt);

// The largest tilt (angle of z_B from vertical) of a transfer on a grid of dt [rad].
double maxTransferTilt(const VehicleParams& vehicle, const TransferTrajectory& transfer, double dt);

}  // namespace quad_grasp_planner
