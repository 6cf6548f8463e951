// Vehicle model of the quadrotor with gripper: physical parameters and rotor allocation.
// Thesis ch. 2 (eq. 2.6-2.8), ch. 7 (force-form allocation, table 7.1); DESIGN.md section 2.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <string>

namespace quad_grasp_planner {

struct VehicleParams {
  double mass = 0.74906;  // m [kg]
  Eigen::Matrix3d inertia = (Eigen::Matrix3d() << 1.008e-2, -1.679e-4, -2.443e-10,  //
                             -1.679e-4, 1.027e-2, -4.740e-6,                       //
                             -2.443e-10, -4.740e-6, 1.946e-2)
                                .finished();  // J, body frame, about the CoM [kg m^2]
  double arm_length = 0.25;          // l: CoM to rotor axis [m]
  double drag_to_thrust = 0.0035;    // c = k_M / k_F: yaw torque per unit rotor force [m]
  double min_rotor_force = 0.0;      // F_i lower limit [N]
  double max_rotor_force = 10.0;     // F_i upper limit [N]
  double gripper_azimuth = M_PI / 4.0;       // alpha of B r_G [rad]
  double gripper_zenith = 3.0 * M_PI / 4.0;  // beta of B r_G [rad]
  double gripper_radius = 1.0;               // rho = |B r_G| [m]
  double min_grasp_duration = 0.1;           // T_g,min: time the gripper needs to close [s]
  double gravity = 9.81;                     // g [m/s^2], acting along -z_W
  // B c: centre of mass relative to the body origin O_B (the rotor plane's centre), body frame [m].
  // Zero for the empty vehicle; a held payload shifts it (withPayload). The rotors then also have to
  // hold the thrust's moment about the centre of mass, c x u1 z_B, and `inertia` is about that centre.
  Eigen::Vector3d com_offset = Eigen::Vector3d::Zero();

  // Empty when the parameters describe a vehicle that can fly; otherwise names the first problem
  // (which parameter, which value, which bound).
  std::string validate() const;
  bool isValid() const { return validate().empty(); }

  // B r_G = rho (sin(beta) cos(alpha), sin(beta) sin(alpha), cos(beta)) [m], body frame.
  Eigen::Vector3d gripperOffsetBody() const;

  // The vehicle holding a point mass [kg] at the gripper centre: total mass, inertia about the shifted
  // centre of mass (parallel-axis theorem for both bodies) and com_offset, |c| = m_p rho / (m + m_p)
  // (2.6 cm for 20 g). <= 0 returns *this. The planner plans a loaded transfer for that centre of mass
  // (legBoundary, centreOfMassOutput). Closures keep O_B as their flat output: exact for the empty
  // vehicle that flies a pick's or a place's (closurePayloadMass), an approximation by d^2(R c)/dt^2
  // for a closure flown holding a payload (a request whose both transfers hold one).
  VehicleParams withPayload(double payload_mass) const;

  // Allocation: (u1, u2, u3, u4) = A (F1, F2, F3, F4) with
  //   u1 = F1+F2+F3+F4, u2 = l(F2-F4), u3 = l(F3-F1), u4 = c(F1-F2+F3-F4).
  Eigen::Matrix4d allocationMatrix() const;
  // Thrust u1 [N] and body torque (u2, u3, u4) [N m] from the four rotor forces [N].
  Eigen::Vector4d wrenchFromRotorForces(const Eigen::Vector4d& forces) const;
  // The unique rotor forces that produce thrust u1 [N] and body torque [N m] (no saturation).
  // (Inline: the flat map calls it at every sample of every shaping's constraints.)
  Eigen::Vector4d rotorForcesFromWrench(double thrust, const Eigen::Vector3d& torque_B) const {
    // Closed-form inverse of allocationMatrix().
    const double l = arm_length, c = drag_to_thrust;
    const double u1 = thrust, u2 = torque_B.x(), u3 = torque_B.y(), u4 = torque_B.z();
    const double common = 0.25 * u1, yaw = 0.25 * u4 / c;
    return Eigen::Vector4d(common - 0.5 * u3 / l + yaw, common + 0.5 * u2 / l - yaw,
                           common + 0.5 * u3 / l + yaw, common - 0.5 * u2 / l - yaw);
  }
};

// Rotor speeds [rad/s] from rotor forces [N] through F_i = k_F w_i^2 (thesis eq. 2.6), with the
// thrust coefficient k_F [N s^2 / rad^2] > 0. Negative forces (not realisable) map to speed 0.
Eigen::Vector4d rotorSpeedsFromForces(const Eigen::Vector4d& forces, double thrust_coefficient);

}  // namespace quad_grasp_planner
