// Rigid-body derivative: free fall and hover (thesis eq. 2.7), Euler's equation (2.8).
#include <gtest/gtest.h>

#include "quad_sim_ode/rigid_body.h"

namespace quad_sim_ode {
namespace {

TEST(RigidBody, ZeroThrustFallsAtG) {
  const BodyParams p;
  BodyState s;
  s.velocity = Eigen::Vector3d(1, 2, 3);
  const BodyState d = bodyDerivative(p, s, 0.0, Eigen::Vector3d::Zero());
  EXPECT_TRUE(d.position.isApprox(s.velocity));
  EXPECT_TRUE(d.velocity.isApprox(Eigen::Vector3d(0, 0, -p.gravity)));
}

TEST(RigidBody, WeightThrustHoversAndTorqueFreeSpinKeepsRateForSymmetricAxis) {
  const BodyParams p;
  BodyState s;
  s.omega_B = Eigen::Vector3d(0, 0, 2.0);  // spin about a principal axis: no gyroscopic torque
  const BodyState d = bodyDerivative(p, s, p.mass * p.gravity, Eigen::Vector3d::Zero());
  EXPECT_LT(d.velocity.norm(), 1e-12);
  EXPECT_LT(d.omega_B.norm(), 1e-12);
  // q_dot = 1/2 q (0, w): for q = identity, the vector part is w / 2.
  EXPECT_TRUE(d.attitude.vec().isApprox(Eigen::Vector3d(0, 0, 1.0)));
}

}  // namespace
}  // namespace quad_sim_ode
