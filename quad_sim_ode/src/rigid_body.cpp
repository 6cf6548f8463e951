// Newton-Euler rigid-body derivative (thesis eq. 2.3, 2.7, 2.8).
#include "quad_sim_ode/rigid_body.h"

#include <Eigen/Cholesky>

namespace quad_sim_ode {

BodyState bodyDerivative(const BodyParams& p, const BodyState& s, double thrust,
                         const Eigen::Vector3d& torque_B) {
  BodyState d;
  d.position = s.velocity;
  d.velocity = (thrust / p.mass) * (s.attitude * Eigen::Vector3d::UnitZ()) -
               p.gravity * Eigen::Vector3d::UnitZ();
  const Eigen::Quaterniond omega_q(0.0, s.omega_B.x(), s.omega_B.y(), s.omega_B.z());
  d.attitude.coeffs() = 0.5 * (s.attitude * omega_q).coeffs();
  d.omega_B = p.inertia.ldlt().solve(torque_B - s.omega_B.cross(p.inertia * s.omega_B));
  return d;
}

}  // namespace quad_sim_ode
