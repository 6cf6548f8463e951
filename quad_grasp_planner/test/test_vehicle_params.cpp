// Vehicle model: validation and rotor allocation both ways (DESIGN.md section 2, thesis eq. 2.6).
#include <gtest/gtest.h>

#include "quad_grasp_planner/vehicle_params.h"
#include "test_utils.h"

namespace quad_grasp_planner {
namespace {

TEST(VehicleParams, Table71DefaultsAreValid) {
  const VehicleParams v;
  EXPECT_EQ(v.validate(), "");
  EXPECT_NEAR(v.gripperOffsetBody().norm(), v.gripper_radius, 1e-12);
  // beta = 3 pi / 4: the gripper hangs below the rotor plane.
  EXPECT_LT(v.gripperOffsetBody().z(), 0.0);
}

TEST(VehicleParams, ValidationNamesTheProblem) {
  VehicleParams v;
  v.mass = -1.0;
  EXPECT_NE(v.validate().find("mass"), std::string::npos) << v.validate();
  v = VehicleParams();
  v.max_rotor_force = 1.0;  // 4 F_max = 4 N < m g = 7.35 N
  EXPECT_NE(v.validate().find("cannot hover"), std::string::npos) << v.validate();
  v = VehicleParams();
  v.min_rotor_force = 5.0;
  v.max_rotor_force = 4.0;
  EXPECT_NE(v.validate().find("max_rotor_force"), std::string::npos) << v.validate();
  v = VehicleParams();
  v.inertia(0, 0) = -1.0;
  EXPECT_NE(v.validate().find("inertia"), std::string::npos) << v.validate();
  v = VehicleParams();
  v.arm_length = std::nan("");
  EXPECT_NE(v.validate().find("arm_length"), std::string::npos) << v.validate();
}

TEST(VehicleParams, WithPayloadIsTheCompositeRigidBody) {
  const VehicleParams v;
  EXPECT_TRUE(v.withPayload(0.0).inertia.isApprox(v.inertia, 0.0));
  EXPECT_EQ(v.withPayload(0.0).com_offset, Eigen::Vector3d::Zero());
  const double m_p = 0.05;
  const VehicleParams loaded = v.withPayload(m_p);
  EXPECT_EQ(loaded.validate(), "");
  EXPECT_NEAR(loaded.mass, v.mass + m_p, 1e-15);
  // First moment: M c = m 0 + m_p r_G.
  EXPECT_LT((loaded.mass * loaded.com_offset - m_p * v.gripperOffsetBody()).norm(), 1e-15);
  // Second moment about O_B two ways: J + m_p (|r|^2 I - r r^T) directly, and J_c shifted back from c.
  const auto point = [](double m, const Eigen::Vector3d& r) {
    return Eigen::Matrix3d(m * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose()));
  };
  const Eigen::Matrix3d about_origin = v.inertia + point(m_p, v.gripperOffsetBody());
  EXPECT_LT((loaded.inertia + point(loaded.mass, loaded.com_offset) - about_origin).norm(), 1e-15);
  // The products of inertia a metre-long arm brings: 5 g m^2 at the table 7.1 gripper.
  EXPECT_GT(std::abs(loaded.inertia(0, 2)), 1e-3);
  // A payload the rotors cannot lift is an invalid vehicle, with the reason.
  EXPECT_NE(v.withPayload(4.0).validate().find("cannot hover"), std::string::npos);
}

class AllocationTest : public ::testing::TestWithParam<unsigned> {};

TEST_P(AllocationTest, RoundTripsBothWays) {
  testing::Random rng(GetParam());
  const VehicleParams v;
  for (int i = 0; i < 100; ++i) {
    const Eigen::Vector4d forces(rng.uniform(0, 10), rng.uniform(0, 10), rng.uniform(0, 10),
                                 rng.uniform(0, 10));
    const Eigen::Vector4d wrench = v.wrenchFromRotorForces(forces);
    EXPECT_TRUE(v.rotorForcesFromWrench(wrench(0), wrench.tail<3>()).isApprox(forces, 1e-12));
    // The closed-form inverse agrees with the matrix inverse.
    EXPECT_TRUE((v.allocationMatrix().inverse() * wrench).isApprox(forces, 1e-12));
  }
}

TEST_P(AllocationTest, MatchesTheRotorGeometry) {
  // Torque = sum of r_i x F_i e_z plus the reaction torques +-c F_i, rotors 1..4 at +x, +y, -x, -y;
  // rotors 1 and 3 spin so that their reaction torque is +c F_i about z_B (DESIGN.md section 2).
  testing::Random rng(GetParam());
  const VehicleParams v;
  const Eigen::Vector3d arms[4] = {{v.arm_length, 0, 0}, {0, v.arm_length, 0},
                                   {-v.arm_length, 0, 0}, {0, -v.arm_length, 0}};
  const double spin[4] = {1.0, -1.0, 1.0, -1.0};
  const Eigen::Vector4d forces(rng.uniform(0, 10), rng.uniform(0, 10), rng.uniform(0, 10),
                               rng.uniform(0, 10));
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();
  for (int i = 0; i < 4; ++i) {
    torque += arms[i].cross(forces(i) * Eigen::Vector3d::UnitZ());
    torque.z() += spin[i] * v.drag_to_thrust * forces(i);
  }
  const Eigen::Vector4d wrench = v.wrenchFromRotorForces(forces);
  EXPECT_NEAR(wrench(0), forces.sum(), 1e-12);
  EXPECT_TRUE(wrench.tail<3>().isApprox(torque, 1e-12)) << wrench.transpose();
}

TEST(RotorSpeeds, InvertTheThrustLaw) {
  const double k_f = 1.5e-5;
  const Eigen::Vector4d forces(1.0, 2.0, 0.0, -1.0);
  const Eigen::Vector4d w = rotorSpeedsFromForces(forces, k_f);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(k_f * w(i) * w(i), forces(i), 1e-12);
  EXPECT_EQ(w(3), 0.0);  // a negative force is not realisable
}

INSTANTIATE_TEST_SUITE_P(Seeds, AllocationTest, ::testing::ValuesIn(testing::seeds()));

}  // namespace
}  // namespace quad_grasp_planner
