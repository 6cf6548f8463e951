// Geometric tracking control on SE(3) (Lee, Leok, McClamroch 2010, as simplified by Mellinger & Kumar
// 2011; thesis ch. 8 eq. 8.1-8.7), split as in the lab (thesis ch. 9):
//  - base station (motion capture, 100 Hz): desired force f_d = m a_t + K_p e_p + K_v e_v (+ K_i int e_p)
//    + m g e3, thrust u1 = f_d . z_B, desired attitude R_d from f_d and the reference yaw, desired body
//    rates and accelerations from the flat map applied to the corrected jerk and snap (the thesis'
//    h_d, l_d), the attitude term K_R e_R and the references rotated into the current body frame;
//  - onboard (IMU gyro, 500 Hz): tau = K_R e_R + K_w (w_ref - w) + w x J w + J (w_dot_ref - w x w_ref),
//    then allocation to rotor forces with saturation.
// Sign conventions of the thesis: e_R = 1/2 vee(R^T R_d - R_d^T R), e_w = R^T R_d w_d - w ("desired
// minus actual"), so positive gains restore.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <string>

#include "quad_grasp_planner/flat_map.h"
#include "quad_grasp_planner/vehicle_params.h"

namespace quad_se3_controller {

using quad_grasp_planner::FlatOutput;
using quad_grasp_planner::VehicleParams;

struct ControllerGains {
  Eigen::Vector3d kp = Eigen::Vector3d(7.0, 7.0, 9.0);   // K_p, world axes [N/m]
  Eigen::Vector3d kv = Eigen::Vector3d(4.0, 4.0, 5.0);   // K_v [N s/m]
  Eigen::Vector3d ki = Eigen::Vector3d::Zero();          // K_i [N/(m s)]; 0 disables the integral
  double integral_limit = 1.0;                           // |K_i int e_p| per axis [N]
  Eigen::Vector3d kr = Eigen::Vector3d(2.0, 2.0, 0.4);   // K_R, body axes [N m/rad]
  Eigen::Vector3d kw = Eigen::Vector3d(0.17, 0.17, 0.07);  // K_omega [N m s/rad]
  double max_tilt = 1.2;                                 // limit on the angle of f_d from vertical [rad]
  double min_thrust_ratio = 0.3;                         // floor of u1 / (m g), keeps torque authority
  // Clamp of the z component of e_R [rad]: yaw authority (k_M/k_F = 3.5 mm) is small. K_R's yaw times it
  // (0.036 N m, as 0.12 x 0.3 before the stiffer yaw gain) is the most a yaw error asks: a few mrad get the
  // stiff gain, a large step the torque it always had (with 0.3 the loaded 1.36 rad step of the gtest
  // ClosedLoop.YawRecoversWithAHeldPayload ends 0.41 rad off after 10 s).
  double max_yaw_error = 0.09;

  std::string validate() const;
};

// What the base station knows of the vehicle: from motion capture (and its velocity estimate).
struct MocapState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // world [m]
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // world [m/s]
  Eigen::Matrix3d R_W_B = Eigen::Matrix3d::Identity();  // as measured (its instant is the pose's)
  // The attitude predicted for the instant the command acts, where the caller has one: what the thrust is
  // projected on, the acceleration error is taken from and the reference rates are expressed in (not e_R,
  // whose age the onboard loop removes with its own gyro).
  bool has_acting_attitude = false;
  Eigen::Matrix3d R_W_B_acting = Eigen::Matrix3d::Identity();
};

// One base-station command (the content of quad_grasp_msgs/AttitudeCommand).
struct AttitudeCommand {
  double thrust = 0.0;                                           // u1 [N]
  double thrust_rate = 0.0;                                      // du1/dt of the reference [N/s]
  double payload_mass = 0.0;                                     // held payload the command assumes [kg]
  Eigen::Matrix3d R_W_Bd = Eigen::Matrix3d::Identity();          // desired attitude
  Eigen::Vector3d attitude_torque_B = Eigen::Vector3d::Zero();   // K_R e_R, current body frame [N m]
  Eigen::Vector3d attitude_error_B = Eigen::Vector3d::Zero();    // e_R (yaw part clamped) [rad]: what the onboard loop uses
  Eigen::Vector3d velocity_W = Eigen::Vector3d::Zero();          // the velocity estimate it was computed from [m/s]
  Eigen::Vector3d position_W = Eigen::Vector3d::Zero();          // and the position estimate [m]
  bool has_position = false;                                     // position_W is set
  Eigen::Vector3d omega_ref_B = Eigen::Vector3d::Zero();         // R^T R_d w_d [rad/s]
  Eigen::Vector3d omega_dot_ref_B = Eigen::Vector3d::Zero();     // feedForwardAcceleration(R^T R_d, w_dot_d) [rad/s^2]
  // The reference's rate of change of omega_dot_ref_B over the control period that follows [rad/s^3]: a
  // fast transfer's angular acceleration reverses by 30-90 rad/s^2 within 40 ms, and held between packets
  // it lags by half a packet (BaseStation sets it; the controller alone leaves it zero).
  Eigen::Vector3d omega_ddot_ref_B = Eigen::Vector3d::Zero();
};

// Diagnostics of one base-station update.
struct TrackingErrors {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // e_p = r_t - r [m]
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // e_v [m/s]
  Eigen::Vector3d attitude = Eigen::Vector3d::Zero();  // e_R
  bool tilt_limited = false;
  bool flat_map_singular = false;
};

// A payload held at the gripper centre is modelled by VehicleParams::withPayload: centre of mass
// c = m_p r_G / M (body frame, from O_B) and the composite inertia about c.

// The attitude gains scaled per axis by the ratio of the inertia that axis' loop sees, 1 / (J^-1)_ii (a
// torque about axis i alone accelerates the body about i by (J^-1)_ii), loaded to nominal, so that each
// loop keeps its bandwidth with a payload. With the payload 1 m out at the gripper the products of
// inertia make that 14 % (roll, pitch) and 17 % (yaw) less than the diagonal's J_c,ii / J_ii for 20 g,
// and scaling by the diagonal over-gained the loaded loops: their torque noise, coupled into yaw by the
// products of inertia, took loaded departures to the rotor limits (README, "Notes").
ControllerGains scaledForInertia(const ControllerGains& gains, const Eigen::Matrix3d& nominal,
                                 const Eigen::Matrix3d& actual);

// e_R = 1/2 vee(R^T R_d - R_d^T R): zero iff R = R_d, |e_R| = sin(angle between them). Depends on
// R only, so q and -q give the same error (no unwinding).
Eigen::Vector3d attitudeError(const Eigen::Matrix3d& R_W_B, const Eigen::Matrix3d& R_W_Bd);
// e_R with its z (yaw) component clamped to +-gains.max_yaw_error.
Eigen::Vector3d clampYawError(const Eigen::Vector3d& e_R, const ControllerGains& gains);

// The base-station part: position loop, desired attitude and its derivatives, K_R e_R. The only state
// is the optional integral of the position error, reset by reset().
class BaseStationController {
 public:
  BaseStationController(const VehicleParams& vehicle, const ControllerGains& gains);
  // dt: time since the previous update [s] (for the integral term).
  AttitudeCommand update(const MocapState& state, const FlatOutput& reference, double dt,
                         TrackingErrors* errors = nullptr);
  void reset() { integral_.setZero(); }
  // A held payload of `mass` [kg] at the gripper centre (0 releases it): the thrust feed-forward uses the
  // composite mass, the attitude gains follow the composite inertia, and the torque about O_B gets the
  // moment c x (u1 e3) that the thrust, applied at O_B, has about the shifted centre of mass c.
  void setPayload(double mass) { payload_mass_ = std::max(0.0, mass); }
  // Scales K_p and K_v (not the feed-forward): with the gripper a metre from the body, a corrective tilt
  // swings the gripper the wrong way first, so the closure is flown softer (1 = nominal).
  void setPositionGainScale(double scale) { position_gain_scale_ = std::clamp(scale, 0.0, 1.0); }
  double payloadMass() const { return payload_mass_; }
  // The payload the plan's yaw torque is taken with [kg], where it differs from the held one: across a
  // payload change the reference's smoothed snap mixes the two phases' kinematics, and their yaw torques
  // are each phase's own vehicle's (a pick's loaded departure yaws at -4 rad/s^2 with its yaw torque
  // cancelled by the payload's products of inertia). < 0: the held payload's (setPayload).
  void setPlanPayload(double mass) { plan_payload_mass_ = mass; }

 private:
  VehicleParams vehicle_;
  ControllerGains gains_;
  double payload_mass_ = 0.0;
  double plan_payload_mass_ = -1.0;
  double position_gain_scale_ = 1.0;
  Eigen::Vector3d integral_ = Eigen::Vector3d::Zero();
};

// The reference's angular acceleration w_dot_d (desired body frame) as the feed-forward in the body frame
// that R_B_Bd = R^T R_d relates it to: rotated for roll and pitch, its yaw component the reference's own.
// Rotated in full (eq. 8.7's J R^T R_d Omega_dot_d), an attitude error turns a fast turn's roll or pitch
// acceleration into yaw torque the plan does not have: 10 mrad at 110 rad/s^2 is 21 mN m, 1.5 N a rotor at
// the yaw allocation's 71 N per N m (README, "Notes": "The feed-forward's yaw row").
Eigen::Vector3d feedForwardAcceleration(const Eigen::Matrix3d& R_B_Bd, const Eigen::Vector3d& w_dot_d);

// Lee et al.'s term -J (omega x omega_ref) (eq. 8.7's -J hat(Omega) R^T R_d Omega_d: the reference rate seen
// from the turning body), in roll and pitch only. With omega = omega_ref + delta it is -J (delta x omega_ref),
// a torque from rate errors times the body rate; its yaw row turns a roll or pitch rate error into yaw
// torque, 16 mN m (1.1 N per rotor, at the yaw allocation's 71 N per N m) from 0.3 rad/s at 1.5 rad/s in a
// loaded departure, which rotors riding the planning margin cannot give. Left out there, the same coupling
// moves the yaw a few mrad, which the yaw loop corrects (README, "Notes", "The rate coupling's yaw row").
Eigen::Vector3d rateCouplingTorque(const Eigen::Matrix3d& J, const Eigen::Vector3d& omega_B,
                                   const Eigen::Vector3d& omega_ref_B);

// The onboard part: body torque from a base-station command and the gyro rates (with the command's
// payload, the composite inertia and the scaled K_omega).
Eigen::Vector3d onboardTorque(const VehicleParams& vehicle, const ControllerGains& gains,
                              const AttitudeCommand& command, const Eigen::Vector3d& gyro_B);
// The same with the command's inertia J and K_omega given (the onboard loop finds them once per packet, not
// at every IMU sample).
Eigen::Vector3d onboardTorque(const Eigen::Matrix3d& J, const Eigen::Vector3d& kw, const AttitudeCommand& command,
                              const Eigen::Vector3d& gyro_B);

// The unsplit law (eq. 8.7, the rate coupling's yaw row left out as onboard) with the true state, for
// comparison with the split one.
Eigen::Vector3d attitudeTorque(const VehicleParams& vehicle, const ControllerGains& gains,
                               const Eigen::Matrix3d& R_W_B, const Eigen::Vector3d& omega_B,
                               const Eigen::Matrix3d& R_W_Bd, const Eigen::Vector3d& omega_d_Bd,
                               const Eigen::Vector3d& omega_dot_d_Bd);

// Rotor allocation with saturation. Priority: thrust, then roll/pitch torque, then yaw torque: when the
// unsaturated forces leave [F_min, F_max], the yaw torque is scaled down first, then roll/pitch, and
// only then is the thrust clamped to what four rotors can give. With yaw_reserve r > 0 the yaw torque takes
// only the room the thrust and roll/pitch leave short of [F_min + r, F_max - r] (no rotor is moved by it
// beyond that band, nor further out than the others put it): yaw is the slowest loop, and the weakest (71 N
// of rotor difference per N m), and a few mrad of yaw error otherwise drive rotors to their limits in the
// fastest turns, where the roll and pitch loops need the room (README, "Notes": "The yaw's reserve").
struct Allocation {
  Eigen::Vector4d forces = Eigen::Vector4d::Zero();  // [N]
  bool saturated = false;
  double yaw_scale = 1.0;         // fraction of the yaw torque kept
  double roll_pitch_scale = 1.0;  // fraction of the roll/pitch torque kept
};
Allocation allocate(const VehicleParams& vehicle, double thrust, const Eigen::Vector3d& torque_B,
                    double yaw_reserve = 0.0);

// Velocity from motion-capture positions: an alpha-beta filter whose prediction uses the known
// acceleration (the commanded thrust along the measured z_B minus gravity), so that small gains
// suffice and the estimate is neither noisy nor late. Its output can be predicted to any instant (the
// capture latency, the age of the last pose and the link delay all vary, so the caller says when).
// Its only state is explicit and resettable.
class VelocityEstimator {
 public:
  // alpha, beta: filter gains in (0, 1], (0, 2).
  explicit VelocityEstimator(double alpha = 0.3, double beta = 0.03);
  void reset();
  // A measurement taken at `stamp` [s], with the acceleration acting since the previous one [m/s^2].
  // Out-of-order or repeated stamps are ignored.
  void update(double stamp, const Eigen::Vector3d& position,
              const Eigen::Vector3d& acceleration = Eigen::Vector3d::Zero());
  bool initialised() const { return initialised_; }
  // Filtered state at the last measurement's stamp.
  Eigen::Vector3d velocity() const { return velocity_; }
  Eigen::Vector3d position() const { return position_; }
  // State predicted to `time` [s] with the last known acceleration.
  Eigen::Vector3d positionAt(double time) const {
    const double h = time - stamp_;
    return position_ + velocity_ * h + 0.5 * acceleration_ * h * h;
  }
  Eigen::Vector3d velocityAt(double time) const { return velocity_ + acceleration_ * (time - stamp_); }
  double stamp() const { return stamp_; }

 private:
  double alpha_, beta_;
  bool initialised_ = false;
  double stamp_ = 0.0;
  Eigen::Vector3d position_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d acceleration_ = Eigen::Vector3d::Zero();
};

// Onboard attitude estimate for the failsafe: gyro integration corrected toward the accelerometer's
// gravity direction (complementary filter). Only roll and pitch are observable; yaw drifts.
class AttitudeEstimator {
 public:
  explicit AttitudeEstimator(double accel_gain = 1.0) : gain_(accel_gain) {}
  void reset(const Eigen::Quaterniond& q) { q_ = q.normalized(); }
  void update(double dt, const Eigen::Vector3d& gyro_B, const Eigen::Vector3d& specific_force_B);
  // The gyro alone over dt (no accelerometer correction): brings a reset to an older measurement to now.
  void propagate(double dt, const Eigen::Vector3d& gyro_B);
  const Eigen::Quaterniond& attitude() const { return q_; }

 private:
  double gain_;  // [rad/s per unit tilt error]
  Eigen::Quaterniond q_ = Eigen::Quaterniond::Identity();
};

}  // namespace quad_se3_controller
