// Quadrotor rigid-body dynamics from first principles (Newton-Euler, thesis ch. 2, eq. 2.7-2.8),
// written independently of the planner so that the simulator checks it.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace quad_sim_ode {

struct BodyParams {
  double mass = 0.74906;  // [kg]
  Eigen::Matrix3d inertia = Eigen::Vector3d(1.008e-2, 1.027e-2, 1.946e-2).asDiagonal();  // [kg m^2]
  double gravity = 9.81;  // [m/s^2]
};

// State integrated by odeint: position (world) [m], velocity (world) [m/s], attitude q_W_B
// (w, x, y, z; re-normalised by the caller), body rates [rad/s].
struct BodyState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Quaterniond attitude = Eigen::Quaterniond::Identity();
  Eigen::Vector3d omega_B = Eigen::Vector3d::Zero();
};

// Time derivative of the state under thrust u1 along z_B [N] and body torque [N m]:
//   m v_dot = u1 R e3 - m g e3,  q_dot = 1/2 q (0, omega_B),  J w_dot = tau - w x J w.
BodyState bodyDerivative(const BodyParams& p, const BodyState& s, double thrust,
                         const Eigen::Vector3d& torque_B);

}  // namespace quad_sim_ode
