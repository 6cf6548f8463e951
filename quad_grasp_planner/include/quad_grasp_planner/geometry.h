// Small SO(3) helpers shared by the planner and the controller (thesis ch. 2, eq. 2.1-2.3).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace quad_grasp_planner {

// hat(w) v = w x v.
inline Eigen::Matrix3d hat(const Eigen::Vector3d& w) {
  Eigen::Matrix3d m;
  m << 0.0, -w.z(), w.y(),  //
      w.z(), 0.0, -w.x(),   //
      -w.y(), w.x(), 0.0;
  return m;
}

// Inverse of hat() for a skew-symmetric matrix (the skew part of any matrix).
inline Eigen::Vector3d vee(const Eigen::Matrix3d& m) {
  return 0.5 * Eigen::Vector3d(m(2, 1) - m(1, 2), m(0, 2) - m(2, 0), m(1, 0) - m(0, 1));
}

inline Eigen::Matrix3d rotX(double a) {
  const double c = std::cos(a), s = std::sin(a);
  return (Eigen::Matrix3d() << 1, 0, 0, 0, c, -s, 0, s, c).finished();
}
inline Eigen::Matrix3d rotY(double a) {
  const double c = std::cos(a), s = std::sin(a);
  return (Eigen::Matrix3d() << c, 0, s, 0, 1, 0, -s, 0, c).finished();
}
inline Eigen::Matrix3d rotZ(double a) {
  const double c = std::cos(a), s = std::sin(a);
  return (Eigen::Matrix3d() << c, -s, 0, s, c, 0, 0, 0, 1).finished();
}

// R_W_B = Rz(yaw) Ry(pitch) Rx(roll) (eq. 2.1).
inline Eigen::Matrix3d rotationFromRpy(double roll, double pitch, double yaw) {
  return rotZ(yaw) * rotY(pitch) * rotX(roll);
}

// (roll, pitch, yaw) of R_W_B on the branch cos(pitch) >= 0 (eq. 2.2).
inline Eigen::Vector3d rpyFromRotation(const Eigen::Matrix3d& R) {
  return Eigen::Vector3d(std::atan2(R(2, 1), R(2, 2)),
                         std::atan2(-R(2, 0), std::hypot(R(2, 1), R(2, 2))),
                         std::atan2(R(1, 0), R(0, 0)));
}

// Angle wrapped to (-pi, pi].
inline double wrapToPi(double a) {
  a = std::remainder(a, 2.0 * M_PI);
  return a <= -M_PI ? a + 2.0 * M_PI : a;
}

// The angle equal to a modulo 2 pi that is nearest to reference (for unwrapped yaw).
inline double unwrapNear(double a, double reference) { return reference + wrapToPi(a - reference); }

}  // namespace quad_grasp_planner
