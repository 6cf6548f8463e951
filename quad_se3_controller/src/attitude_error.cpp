// Attitude and angular-velocity errors on SO(3) (Lee et al. 2010, eq. 10-11; thesis eq. 8.7).
#include "quad_se3_controller/attitude_error.h"

#include "quad_grasp_planner/geometry.h"

namespace quad_se3_controller {

Eigen::Vector3d attitudeError(const Eigen::Matrix3d& R, const Eigen::Matrix3d& R_d) {
  return 0.5 * quad_grasp_planner::vee(R_d.transpose() * R - R.transpose() * R_d);
}

Eigen::Vector3d angularVelocityError(const Eigen::Matrix3d& R, const Eigen::Vector3d& omega_B,
                                     const Eigen::Matrix3d& R_d, const Eigen::Vector3d& omega_Bd) {
  return omega_B - R.transpose() * R_d * omega_Bd;
}

}  // namespace quad_se3_controller
