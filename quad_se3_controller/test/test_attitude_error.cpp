// SO(3) attitude error: zero at equality, sin(angle) magnitude, antisymmetry, no unwinding.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <random>

#include "quad_grasp_planner/geometry.h"
#include "quad_se3_controller/attitude_error.h"

namespace quad_se3_controller {
namespace {

class AttitudeErrorTest : public ::testing::TestWithParam<unsigned> {};

TEST_P(AttitudeErrorTest, ZeroForEqualAttitudesAndSinAngleOtherwise) {
  std::mt19937 rng(GetParam());
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 50; ++i) {
    const Eigen::Matrix3d R = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized().toRotationMatrix();
    EXPECT_LT(attitudeError(R, R).norm(), 1e-15);
    const Eigen::Vector3d axis = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    const double angle = 3.0 * std::abs(u(rng));
    const Eigen::Matrix3d R_d = R * Eigen::AngleAxisd(angle, axis).toRotationMatrix();
    const Eigen::Vector3d e = attitudeError(R, R_d);
    EXPECT_NEAR(e.norm(), std::sin(angle), 1e-12);
    // R = R_d exp(-angle axis): the error points along -axis (body frame), restoring toward R_d.
    EXPECT_GT(-e.dot(axis), 0.0);
    EXPECT_TRUE(attitudeError(R_d, R).isApprox(-e, 1e-12));  // antisymmetric
    // q and -q are the same attitude: the error is the same.
    const Eigen::Quaterniond q(R_d);
    const Eigen::Quaterniond q_neg(-q.w(), -q.x(), -q.y(), -q.z());
    EXPECT_TRUE(attitudeError(R, q_neg.toRotationMatrix()).isApprox(e, 1e-12));
  }
}

INSTANTIATE_TEST_SUITE_P(Seeds, AttitudeErrorTest, ::testing::Values(1u, 2u, 3u, 4u));

}  // namespace
}  // namespace quad_se3_controller
