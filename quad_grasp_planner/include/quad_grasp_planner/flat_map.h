// Differential flatness of the quadrotor with flat outputs sigma = (x, y, z, psi), ZYX angles.
// Forward map: thesis eq. 4.1-4.13 (after Mellinger-Kumar 2011, re-derived for R = Rz Ry Rx with the
// corrected third components r and r_dot); inverse map: thesis section 4.3.
// Construction: z_B = t / |t| with t = a + g e3; x_B = (y_C x z_B) / |y_C x z_B| with
// y_C = (-sin psi, cos psi, 0); y_B = z_B x x_B. |y_C x z_B| = |cos(roll)|: singular at roll = +-90 deg.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "quad_grasp_planner/vehicle_params.h"

namespace quad_grasp_planner {

// Flat outputs and their derivatives at one instant, world frame.
struct FlatOutput {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();      // [m]
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();      // [m/s]
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();  // [m/s^2]
  Eigen::Vector3d jerk = Eigen::Vector3d::Zero();          // [m/s^3]
  Eigen::Vector3d snap = Eigen::Vector3d::Zero();          // [m/s^4]
  double yaw = 0.0;               // [rad]
  double yaw_rate = 0.0;          // [rad/s]
  double yaw_acceleration = 0.0;  // [rad/s^2]
};

// Full state and inputs of the vehicle that the flat outputs determine.
struct VehicleState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();       // r_B, world [m]
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();       // world [m/s]
  Eigen::Matrix3d R_W_B = Eigen::Matrix3d::Identity();      // attitude
  Eigen::Vector3d omega_B = Eigen::Vector3d::Zero();        // body rates (p, q, r) [rad/s]
  Eigen::Vector3d omega_dot_B = Eigen::Vector3d::Zero();    // body angular acceleration [rad/s^2]
  double thrust = 0.0;               // u1 [N]
  double thrust_rate = 0.0;          // du1/dt [N/s]
  double thrust_acceleration = 0.0;  // d2u1/dt2 [N/s^2]
  Eigen::Vector3d torque_B = Eigen::Vector3d::Zero();       // (u2, u3, u4) = J w_dot + w x J w [N m]
  Eigen::Vector4d rotor_forces = Eigen::Vector4d::Zero();   // F1..F4 [N], unsaturated
};

enum class FlatMapStatus {
  kOk,
  kNonFinite,                 // NaN or Inf in the input
  kThrustDirectionUndefined,  // |a + g e3| ~ 0: free fall, z_B undefined
  kRollSingular,              // cos(roll) ~ 0: z_B parallel to y_C, x_B undefined
  kPitchSingular,             // inverse map only: cos(pitch) ~ 0, yaw rate undefined
};
const char* toString(FlatMapStatus status);

// The part of the forward flat map that depends on the acceleration and the yaw alone: the attitude, the
// thrust per unit mass |a + g e3| and the terms of the yaw constraint x_B . y_C = 0 (flat_map.cpp).
struct FlatAttitude {
  double cos_yaw = 1.0, sin_yaw = 0.0;
  Eigen::Matrix3d R_W_B = Eigen::Matrix3d::Identity();
  double thrust_acceleration = 0.0;  // |a + g e3| [m/s^2]
  double n = 1.0, c1 = 0.0, c2 = 1.0, y_b_dot_x_c = 0.0, z_b_dot_x_c = 0.0;
};

// Forward flat map. On any status other than kOk, *state is left untouched (never NaN). With `attitude`,
// also its first stage.
FlatMapStatus flatToState(const VehicleParams& vehicle, const FlatOutput& flat, VehicleState* state,
                          FlatAttitude* attitude = nullptr);

// The forward flat map in its two stages, for a caller that varies some flat inputs at fixed others (finite
// differences): the same arithmetic as flatToState, which is the two in sequence, so the same bits. The
// first: the attitude from the acceleration and the yaw's cosine and sine (the input is not checked for NaN).
FlatMapStatus flatAttitude(const VehicleParams& vehicle, const Eigen::Vector3d& acceleration, double cos_yaw,
                           double sin_yaw, FlatAttitude* attitude);
// The second: the rest of the state from that attitude and the jerk, snap, yaw rate and yaw acceleration of
// `flat` (whose acceleration and yaw the attitude must be of).
void flatStateFromAttitude(const VehicleParams& vehicle, const FlatAttitude& attitude, const FlatOutput& flat,
                           VehicleState* state);

// The flat output of a vehicle whose centre of mass is off O_B (VehicleParams::com_offset c: a held
// payload). The flat map is exact for the centre of mass r_C = r_B + R c (Newton's law holds for r_C,
// Euler's equation about it), not for O_B, which also moves by d^2(R c)/dt^2 = R (w_dot x c + w x (w x c)):
// about 0.5 m/s^2 for a 20 g payload (|c| = 2.6 cm) at 15 rad/s^2. So a leg flown with a payload is
// planned for r_C. Only the position and velocity differ between the two, v_C = v_B + R (w x c); the
// acceleration, jerk, snap and yaw are the planned (centre-of-mass) flat output's, so the attitude, body
// rates and thrust of a state are the same either way. Both return `flat` unchanged when c = 0, and where
// the flat map is singular.
// A state given at O_B (position and velocity of O_B, the rest the flat output's) -> at the centre of mass.
FlatOutput centreOfMassOutput(const VehicleParams& vehicle, const FlatOutput& flat);
// And back, with `state` the flat map of `flat` (for R and w).
FlatOutput bodyOriginOutput(const VehicleParams& vehicle, const FlatOutput& flat, const VehicleState& state);

// Input of the inverse flat map: a rigid-body state plus what is known of the inputs.
struct InverseFlatInput {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();   // world [m]
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();   // world [m/s]
  Eigen::Matrix3d R_W_B = Eigen::Matrix3d::Identity();
  Eigen::Vector3d omega_B = Eigen::Vector3d::Zero();    // [rad/s]
  double thrust = 0.0;               // u1 [N], required (> 0)
  double thrust_rate = 0.0;          // du1/dt [N/s]: 0 gives the minimum-norm jerk (eq. 4.15)
  double thrust_acceleration = 0.0;  // d2u1/dt2 [N/s^2], used with the torque
  bool has_torque = false;           // when false, yaw_acceleration and snap come out zero
  Eigen::Vector3d torque_B = Eigen::Vector3d::Zero();   // (u2, u3, u4) [N m]
};

// Inverse flat map: the flat outputs and derivatives that reproduce the given state (section 4.3).
// Yaw is taken on the branch the forward map reconstructs (cos(roll) > 0).
FlatMapStatus stateToFlat(const VehicleParams& vehicle, const InverseFlatInput& in, FlatOutput* flat);

// Yaw of an attitude on the branch the forward map reconstructs: the heading of the horizontal
// unit vector y_C orthogonal to x_B with y_C . y_B > 0. Returns false when undefined.
bool flatYawFromRotation(const Eigen::Matrix3d& R_W_B, double* yaw);

}  // namespace quad_grasp_planner
