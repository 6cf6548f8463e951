// The reference for the planner's optimality: the vehicle's true minimum time between two full
// states, by direct multiple shooting of the rigid-body model with IPOPT (a benchmark-only
// dependency: the planner never links it).
//
// Model (the simulator's truth without drag and ground): body origin = centre of mass,
//   p' = v,  v' = (u1 / m) z_B - g e3,  q' = q (x) (0, w) / 2,  w' = J^-1 (tau - w x J w),
// (u1, tau) = A F (VehicleParams::allocationMatrix), rotor forces F in [F_min, F_max]; optionally a
// first-order motor lag F' = (F_cmd - F) / tau_m, then F is a state (continuous) and F_cmd the input.
// The inputs are held constant over N equal intervals of T / N, each integrated with RK4 substeps; the
// defects between intervals are the equality constraints, and their exact Jacobians come from Eigen's
// AutoDiff. The tilt (angle of z_B from vertical) is bounded at every node. The end attitude is three
// linear constraints on the last node's quaternion (the same rotation, on the requested side for the
// winding), not four fixed components: RK4 does not keep |q| = 1, and a fixed norm is a constraint
// nothing controls, on which IPOPT never converged.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "quad_grasp_planner/transfer.h"
#include "quad_grasp_planner/vehicle_params.h"

namespace quad_grasp_planner {
namespace optimality {

struct BodyState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();   // world [m]
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();   // world [m/s]
  Eigen::Quaterniond attitude = Eigen::Quaterniond::Identity();  // q_W_B
  Eigen::Vector3d omega_B = Eigen::Vector3d::Zero();    // body rates [rad/s]
  Eigen::Vector4d rotor_forces = Eigen::Vector4d::Zero();  // [N]: a state with motor lag only
};

struct OcpOptions {
  int intervals = 40;                // N
  int substeps = 2;                  // RK4 steps per interval
  double max_tilt = 1.2;             // at every interior node [rad]; >= pi: none
  // > 0: at every interior node k, both inputs next to it (u_(k-1), u_k) keep rate_margin x (w_x^2 + w_y^2)
  // [N s^2/rad^2] of node k's roll and pitch rates inside the rotor limits: the room the planner's
  // ShapeOptions::rate_margin keeps, so the reference is the minimum under the constraints a plan flown
  // with it keeps (with motor lag, on the commanded forces)
  double rate_margin = 0.0;
  double motor_time_constant = 0.0;  // > 0: first-order rotor lag [s]
  double min_duration = 0.05, max_duration = 30.0;  // [s]
  int max_iterations = 3000;
  double tolerance = 1e-8;           // IPOPT tol
  double verify_dt = 1e-4;           // step of the independent re-integration [s]
  int print_level = 0;               // IPOPT's
  // Minimises T + smoothing / N * sum_k |u_k - u_(k-1)|^2 [s, N]: bang-bang optima have singular arcs
  // (inputs that change nothing), on which the interior point method does not converge; the smoothing
  // picks one of them. The reported duration is the trajectory's T, feasible and so an upper bound of
  // the minimum; 1e-4 costs at most a few milliseconds of it.
  double smoothing = 1e-4;
  bool exact_hessian = false;        // true: central differences of the exact Jacobians; false: IPOPT's
                                     // limited-memory quasi-Newton update (faster and as reliable here)
  std::string mu_strategy = "monotone";  // IPOPT's barrier update: monotone or adaptive
};

// A starting point: the nodes (N + 1) and the inputs (N) of a trajectory of the given duration.
struct OcpGuess {
  double duration = 0.0;
  std::vector<BodyState> nodes;
  std::vector<Eigen::Vector4d> inputs;
};

struct OcpSolution {
  bool converged = false;  // IPOPT reported success (or an acceptable point)
  std::string status;      // IPOPT's return status, or why nothing was solved
  double duration = 0.0;   // T [s]
  std::vector<BodyState> nodes;
  std::vector<Eigen::Vector4d> inputs;
  int iterations = 0;
  double solve_time = 0.0;  // wall [s]
  // The inputs re-integrated from the start state with verify_dt (zero-order hold), against the end:
  double end_position_error = 0.0;  // [m]
  double end_velocity_error = 0.0;  // [m/s]
  double end_attitude_error = 0.0;  // angle of q_end^-1 q [rad]
  double end_rate_error = 0.0;      // [rad/s]
  double max_tilt = 0.0;            // along the re-integration [rad]
  double min_force = 0.0, max_force = 0.0;  // of the inputs [N]
  bool verified(double position_tolerance = 0.01, double attitude_tolerance = 0.02) const {
    return converged && end_position_error <= position_tolerance && end_attitude_error <= attitude_tolerance;
  }
};

// The full state of a transfer at time t (by the flat map).
BodyState stateOf(const VehicleParams& vehicle, const TransferTrajectory& transfer, double t);

// A transfer sampled at the shooting grid: quaternions made continuous along it (so the last one carries
// the transfer's yaw winding), inputs the rotor forces at each interval's middle.
OcpGuess guessFrom(const VehicleParams& vehicle, const TransferTrajectory& transfer, int intervals);

// Minimum-time trajectory from `start` to `end` (position, velocity, attitude, rates; with motor lag,
// the rotor forces too), from `guess`. The vehicle's com_offset must be zero (no payload).
OcpSolution solveMinTime(const VehicleParams& vehicle, const BodyState& start, const BodyState& end,
                         const OcpGuess& guess, const OcpOptions& options);

// Integrates piecewise-constant inputs (inputs.size() equal intervals over `duration`) from `start`
// with RK4 steps of at most dt; *max_tilt (if given) is the largest tilt met [rad].
BodyState integrate(const VehicleParams& vehicle, const BodyState& start, const std::vector<Eigen::Vector4d>& inputs,
                    double duration, double dt, double motor_time_constant, double* max_tilt = nullptr);

// One shooting interval, as the solver uses it: the state vector x = (p, v, q (w x y z), w[, F]) after
// duration / intervals (substeps RK4 steps) under the input u, and with `jacobian` its derivatives
// with respect to (x, u, duration), from automatic differentiation (exposed for a finite-difference test).
Eigen::VectorXd shootInterval(const VehicleParams& vehicle, double motor_time_constant, const Eigen::VectorXd& x,
                              const Eigen::Vector4d& u, double duration, int intervals, int substeps,
                              Eigen::MatrixXd* jacobian);

// Tilt of an attitude: the angle of z_B from the world's z [rad].
double tiltOf(const Eigen::Quaterniond& q);

}  // namespace optimality
}  // namespace quad_grasp_planner
