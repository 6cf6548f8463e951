// Attitude error on SO(3) (Lee, Leok, McClamroch 2010; Mellinger & Kumar 2011; thesis eq. 8.7).
#pragma once

#include <Eigen/Core>

namespace quad_se3_controller {

// e_R = 1/2 vee(R_d^T R - R^T R_d), body frame. Zero iff R = R_d; |e_R| = sin(angle) for a rotation
// by `angle` between them, so the law never "unwinds" (R and -q give the same R).
Eigen::Vector3d attitudeError(const Eigen::Matrix3d& R_W_B, const Eigen::Matrix3d& R_W_Bd);

// e_omega = omega_B - R^T R_d omega_d: body-rate error with the reference rotated into the body.
Eigen::Vector3d angularVelocityError(const Eigen::Matrix3d& R_W_B, const Eigen::Vector3d& omega_B,
                                     const Eigen::Matrix3d& R_W_Bd, const Eigen::Vector3d& omega_Bd);

}  // namespace quad_se3_controller
