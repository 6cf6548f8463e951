// Gripper-closure trajectories (thesis sections 6.1-6.3): the vehicle rotates rigidly about the
// target so that the gripper centre O_G stays on it, in a frame R with origin on the target that
// translates with the target velocity (6.19):
//   r_B(tau) = r_T + v_T tau + R_W_R(tau) R_r_B,   R_W_B(tau) = R_W_R(tau) R_R_B,   tau = t - t_g,
// with R_r_B = -R_R_B B_r_G (so r_G = r_T exactly).
//  - horizontal (6.1): R_W_R = Rz(zeta_g + Omega tau), R_R_B = Ry(xi_g + beta - pi) Rz(pi - alpha),
//    Omega = direction sqrt(-g tan(xi_g + beta) / (rho sin xi_g)) (6.1-6.3, the printed 6.3 lacks
//    the square root), xi_g in (max(0, pi/2 - beta), pi - beta] (6.10); xi_g = pi - beta hovers.
//  - vertical (6.2): R_W_R = Rz(zeta_g) Ry(xi(tau)), R_R_B = Ry(beta - pi) Rz(pi - alpha), with
//    rho cos(beta) xi'' + rho sin(beta) xi'^2 - g sin(xi + beta) = 0 (6.12), integrated with odeint;
//    higher derivatives of xi in closed form from the ODE. Thrust (6.11):
//    u1 = m rho (xi'^2 cos(beta) - xi'' sin(beta)) - m g cos(xi + beta).
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "quad_grasp_planner/flat_map.h"
#include "quad_grasp_planner/vehicle_params.h"

namespace quad_grasp_planner {

enum class ClosureClass { kHorizontal, kVertical };
const char* toString(ClosureClass c);
// Parses "horizontal" / "vertical"; false otherwise.
bool parseClosureClass(const std::string& name, ClosureClass* out);

struct ClosureParams {
  ClosureClass closure_class = ClosureClass::kHorizontal;
  double zeta = 0.0;      // zeta_g [rad]
  double xi = 0.0;        // xi_g [rad]
  double xi_rate = 0.0;   // vertical: xi_dot at t_g [rad/s]
  double duration = 0.1;  // T_g [s]
  int direction = 1;      // horizontal: sign of Omega_zeta (+1: counter-clockwise seen from above)
};

// Horizontal closure: the admissible interval (lower, upper] of xi_g for a gripper zenith beta
// (eq. 6.10). Empty (lower >= upper) when no horizontal closure exists.
void horizontalXiInterval(double beta, double* lower, double* upper);

class ClosureTrajectory {
 public:
  // Builds the closure for a target at target_position at t_g moving with target_velocity.
  // Returns "" on success, else why the parameters are inadmissible (which bound, which value).
  // Rotor limits are not checked here: see rotorForceRange().
  std::string create(const VehicleParams& vehicle, const ClosureParams& params,
                     const Eigen::Vector3d& target_position, const Eigen::Vector3d& target_velocity);

  // The same closure around a target elsewhere at t_g (the rotor forces do not change: the closure
  // translates with the target).
  void moveTarget(const Eigen::Vector3d& target_position) { target_position_ = target_position; }

  // Picks the 2 pi branch of the yaw so that yaw(0) is nearest to reference [rad].
  void setYawReference(double reference);

  // Flat outputs at tau in [0, duration] (clamped).
  FlatOutput evaluate(double tau) const;
  // Attitude of the rigid rotation, R_W_R(tau) R_R_B (equals the flat map's attitude).
  Eigen::Matrix3d attitude(double tau) const;
  Eigen::Vector3d targetPosition(double tau) const { return target_position_ + target_velocity_ * tau; }
  const Eigen::Vector3d& targetVelocity() const { return target_velocity_; }

  // Vertical: (xi, xi_dot, xi_ddot, xi_dddot, xi_ddddot) at tau; horizontal: (xi_g, 0, 0, 0, 0).
  std::array<double, 5> xiDerivatives(double tau) const;
  // Thrust from the closure's force balance (6.2 / 6.11) [N], independent of the flat map.
  double thrust(double tau) const;
  double horizontalRate() const { return omega_zeta_; }  // Omega_zeta [rad/s]
  const ClosureParams& params() const { return params_; }
  double duration() const { return params_.duration; }

  // Minimum and maximum rotor force over the closure through the flat map, from create(): exact for
  // the horizontal class (constant forces), kVerticalChecks + 1 samples for the vertical one.
  static constexpr int kVerticalChecks = 32;
  void rotorForceRange(double* min_force, double* max_force) const;

  // Vertical class: the longest T <= max_duration from (xi_g, xi_dot_g) during which the thrust
  // stays positive (and the flat map regular), by integrating the ODE at step dt.
  static double verticalThrustDuration(const VehicleParams& vehicle, double xi, double xi_rate,
                                       double max_duration, double dt = 1e-3);

 private:
  // d^k/dtau^k R_W_R(tau), k = 0..4.
  std::array<Eigen::Matrix3d, 5> frameDerivatives(double tau) const;

  VehicleParams vehicle_;
  ClosureParams params_;
  Eigen::Vector3d target_position_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d target_velocity_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R_R_B_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d r_B_R_ = Eigen::Vector3d::Zero();  // CoM in the rotating frame
  double omega_zeta_ = 0.0;
  double min_force_ = 0.0;  // [N]
  double max_force_ = 0.0;  // [N]
  double yaw0_ = 0.0;  // unwrapped yaw at tau = 0
  // Vertical: (xi, xi_dot) on a uniform grid of step grid_step_, from the ODE.
  double grid_step_ = 1e-3;
  std::vector<std::array<double, 2>> xi_grid_;
};

}  // namespace quad_grasp_planner
