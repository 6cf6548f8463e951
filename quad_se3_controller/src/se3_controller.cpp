// SE(3) tracking controller, base station / onboard split (thesis eq. 8.1-8.7, ch. 9; Lee et al.
// 2010; Mellinger & Kumar 2011). See se3_controller.h.
#include "quad_se3_controller/se3_controller.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "quad_grasp_planner/geometry.h"

namespace quad_se3_controller {

using quad_grasp_planner::flatToState;
using quad_grasp_planner::FlatMapStatus;
using quad_grasp_planner::vee;
using quad_grasp_planner::VehicleState;

std::string ControllerGains::validate() const {
  const auto positive = [](const Eigen::Vector3d& v) { return v.allFinite() && (v.array() > 0.0).all(); };
  if (!positive(kp) || !positive(kv)) return "kp and kv must be > 0 on every axis";
  if (!ki.allFinite() || (ki.array() < 0.0).any()) return "ki must be >= 0";
  if (!(integral_limit >= 0.0)) return "integral_limit must be >= 0";
  if (!positive(kr) || !positive(kw)) return "kr and kw must be > 0 on every axis";
  if (!(max_tilt > 0.0 && max_tilt < M_PI_2)) return "max_tilt must lie in (0, pi/2)";
  if (!(min_thrust_ratio >= 0.0 && min_thrust_ratio < 1.0)) return "min_thrust_ratio must lie in [0, 1)";
  if (!(max_yaw_error > 0.0)) return "max_yaw_error must be > 0";
  return "";
}

ControllerGains scaledForInertia(const ControllerGains& gains, const Eigen::Matrix3d& nominal,
                                 const Eigen::Matrix3d& actual) {
  ControllerGains g = gains;
  // The inertia axis i's loop sees is 1 / (J^-1)_ii: a torque about i alone accelerates the body about i
  // by (J^-1)_ii, the other axes taking up the products of inertia.
  const Eigen::Matrix3d nominal_inverse = nominal.inverse(), actual_inverse = actual.inverse();
  for (int i = 0; i < 3; ++i) {
    double ratio = nominal_inverse(i, i) / actual_inverse(i, i);
    if (!(std::isfinite(ratio) && ratio > 0.0)) ratio = actual(i, i) / nominal(i, i);  // (a singular inertia)
    g.kr(i) *= ratio;
    g.kw(i) *= ratio;
  }
  return g;
}

Eigen::Vector3d attitudeError(const Eigen::Matrix3d& R, const Eigen::Matrix3d& R_d) {
  return 0.5 * vee(R.transpose() * R_d - R_d.transpose() * R);
}

Eigen::Vector3d clampYawError(const Eigen::Vector3d& e_R, const ControllerGains& gains) {
  Eigen::Vector3d e = e_R;
  e.z() = std::clamp(e.z(), -gains.max_yaw_error, gains.max_yaw_error);
  return e;
}

BaseStationController::BaseStationController(const VehicleParams& vehicle, const ControllerGains& gains)
    : vehicle_(vehicle), gains_(gains) {}

AttitudeCommand BaseStationController::update(const MocapState& s, const FlatOutput& ref, double dt,
                                              TrackingErrors* errors) {
  const double m = vehicle_.mass + payload_mass_, g = vehicle_.gravity;
  const Eigen::Vector3d e3 = Eigen::Vector3d::UnitZ();
  TrackingErrors e;
  e.position = ref.position - s.position;
  e.velocity = ref.velocity - s.velocity;
  if (dt > 0.0 && (gains_.ki.array() > 0.0).any()) {
    integral_ += e.position * dt;
    for (int i = 0; i < 3; ++i) {
      if (gains_.ki(i) > 0.0) {
        const double bound = gains_.integral_limit / gains_.ki(i);
        integral_(i) = std::clamp(integral_(i), -bound, bound);
      }
    }
  }
  // Desired force (eq. 8.1), with a tilt limit that keeps the vertical component.
  const Eigen::Vector3d kp = position_gain_scale_ * gains_.kp, kv = position_gain_scale_ * gains_.kv;
  Eigen::Vector3d f_d = m * ref.acceleration + kp.cwiseProduct(e.position) + kv.cwiseProduct(e.velocity) +
                        gains_.ki.cwiseProduct(integral_) + m * g * e3;
  f_d.z() = std::max(f_d.z(), 0.2 * m * g);
  const double horizontal = f_d.head<2>().norm(), allowed = f_d.z() * std::tan(gains_.max_tilt);
  if (horizontal > allowed) {
    f_d.head<2>() *= allowed / horizontal;
    e.tilt_limited = true;
  }
  // z_B when the command acts: the measured one is a capture and a link delay old (~20 ms), and in a fast
  // rotation (3 rad/s) 60 mrad off, which e_a below would take for an acceleration error of 0.6 m/s^2.
  const Eigen::Matrix3d& R_acting = s.has_acting_attitude ? s.R_W_B_acting : s.R_W_B;
  const Eigen::Vector3d z_b = R_acting.col(2);
  AttitudeCommand cmd;
  // Eq. 8.4, floored so that the rotors keep attitude authority when z_B points away from f_d (a
  // thrust of zero leaves no torque once the forces saturate at F_min = 0).
  cmd.thrust = std::max(gains_.min_thrust_ratio * m * g, f_d.dot(z_b));

  // Desired attitude and its derivatives: the flat map applied to the desired acceleration and to the
  // jerk and snap corrected by the tracking errors (eq. 8.6 and its derivative). The base station has
  // no body-rate measurement, so the jerk-error term of the snap correction is left out.
  const Eigen::Vector3d kp_m = kp / m, kv_m = kv / m;
  const Eigen::Vector3d e_a = ref.acceleration + g * e3 - (cmd.thrust / m) * z_b;
  FlatOutput desired = ref;
  desired.acceleration = f_d / m - g * e3;
  desired.jerk = ref.jerk + kp_m.cwiseProduct(e.velocity) + kv_m.cwiseProduct(e_a);
  desired.snap = ref.snap + kp_m.cwiseProduct(e_a);
  VehicleState d;
  if (flatToState(vehicle_, desired, &d) != FlatMapStatus::kOk) {
    // Desired attitude undefined (roll of 90 deg about the reference yaw): hold the current one.
    e.flat_map_singular = true;
    d.R_W_B = s.R_W_B;
    d.omega_B.setZero();
    d.omega_dot_B.setZero();
  }
  // The yaw axis' angular acceleration is the reference's, not the corrected flat outputs': the flat yaw
  // (x_B . y_C = 0) turns pitch acceleration into body yaw acceleration by c1 / n (about the tangent of
  // the tilt), so the feedback's snap correction became yaw torque on the weak axis (k_M/k_F = 3.5 mm:
  // 71 N of rotor differential per N m) and, in fast maneuvers, drove single rotors to their limits (a
  // command 0.025 N m off the plan's yaw torque, 7 N of differential: README, "Notes on the mathematics
  // and the control"). Roll and pitch keep the correction; e_R's yaw part takes up the difference.
  // Precisely, the yaw torque is the plan's: with a payload the products of inertia (J_xz, J_yz of some
  // 0.007 kg m^2 for 20 g at the gripper) turn the corrected roll and pitch accelerations into yaw torque
  // too, and in a loaded departure's fast rolls that drove a rotor to 0 N (10 + 5 points: 12-22 ms at a
  // limit in 3 of 20 `thesis_7_4_fixed_target` runs). The yaw acceleration takes the difference.
  VehicleState planned;
  if (!e.flat_map_singular && flatToState(vehicle_, ref, &planned) == FlatMapStatus::kOk) {
    const Eigen::Matrix3d J = payload_mass_ > 0.0 ? vehicle_.withPayload(payload_mass_).inertia : vehicle_.inertia;
    const Eigen::Matrix3d J_plan = plan_payload_mass_ < 0.0 ? J : vehicle_.withPayload(plan_payload_mass_).inertia;
    // (J w_dot)_z = (J_plan w_dot_planned)_z
    d.omega_dot_B.z() = (J_plan.row(2).dot(planned.omega_dot_B) - J.row(2).head<2>().dot(d.omega_dot_B.head<2>())) / J(2, 2);
  }
  cmd.R_W_Bd = d.R_W_B;
  cmd.thrust_rate = cmd.thrust > gains_.min_thrust_ratio * m * g ? d.thrust_rate : 0.0;  // floored: held
  e.attitude = attitudeError(s.R_W_B, d.R_W_B);
  cmd.payload_mass = payload_mass_;
  cmd.attitude_error_B = clampYawError(e.attitude, gains_);
  cmd.velocity_W = s.velocity;
  cmd.position_W = s.position;
  cmd.has_position = true;
  if (payload_mass_ > 0.0) {
    const VehicleParams loaded = vehicle_.withPayload(payload_mass_);
    const ControllerGains scaled = scaledForInertia(gains_, vehicle_.inertia, loaded.inertia);
    cmd.attitude_torque_B =
        scaled.kr.cwiseProduct(clampYawError(e.attitude, gains_)) + loaded.com_offset.cross(cmd.thrust * e3);
  } else {
    cmd.attitude_torque_B = gains_.kr.cwiseProduct(clampYawError(e.attitude, gains_));
  }
  // The reference rates in the body frame of the acting instant too, where the onboard loop compares them
  // with its gyro.
  const Eigen::Matrix3d R_B_Bd = R_acting.transpose() * d.R_W_B;
  cmd.omega_ref_B = R_B_Bd * d.omega_B;
  cmd.omega_dot_ref_B = feedForwardAcceleration(R_B_Bd, d.omega_dot_B);
  if (errors != nullptr) *errors = e;
  return cmd;
}

Eigen::Vector3d onboardTorque(const VehicleParams& vehicle, const ControllerGains& gains,
                              const AttitudeCommand& cmd, const Eigen::Vector3d& w) {
  const Eigen::Matrix3d J = vehicle.withPayload(cmd.payload_mass).inertia;
  return onboardTorque(J, cmd.payload_mass > 0.0 ? scaledForInertia(gains, vehicle.inertia, J).kw : gains.kw, cmd, w);
}

Eigen::Vector3d feedForwardAcceleration(const Eigen::Matrix3d& R_B_Bd, const Eigen::Vector3d& w_dot_d) {
  Eigen::Vector3d a = R_B_Bd * w_dot_d;
  a.z() = w_dot_d.z();
  return a;
}

Eigen::Vector3d rateCouplingTorque(const Eigen::Matrix3d& J, const Eigen::Vector3d& w, const Eigen::Vector3d& w_ref) {
  Eigen::Vector3d coupling = -J * w.cross(w_ref);
  coupling.z() = 0.0;
  return coupling;
}

Eigen::Vector3d onboardTorque(const Eigen::Matrix3d& J, const Eigen::Vector3d& kw, const AttitudeCommand& cmd,
                              const Eigen::Vector3d& w) {
  return cmd.attitude_torque_B + kw.cwiseProduct(cmd.omega_ref_B - w) + w.cross(J * w) + J * cmd.omega_dot_ref_B +
         rateCouplingTorque(J, w, cmd.omega_ref_B);
}

Eigen::Vector3d attitudeTorque(const VehicleParams& vehicle, const ControllerGains& gains,
                               const Eigen::Matrix3d& R, const Eigen::Vector3d& w, const Eigen::Matrix3d& R_d,
                               const Eigen::Vector3d& w_d, const Eigen::Vector3d& w_dot_d) {
  // Eq. 8.7 written out with the true state (the printed last term lost its J: Lee et al. 2010).
  const Eigen::Matrix3d& J = vehicle.inertia;
  const Eigen::Matrix3d R_B_Bd = R.transpose() * R_d;
  const Eigen::Vector3d e_R = clampYawError(0.5 * vee(R_B_Bd - R_B_Bd.transpose()), gains);
  const Eigen::Vector3d e_w = R_B_Bd * w_d - w;
  return gains.kr.cwiseProduct(e_R) + gains.kw.cwiseProduct(e_w) + w.cross(J * w) + J * feedForwardAcceleration(R_B_Bd, w_dot_d) +
         rateCouplingTorque(J, w, R_B_Bd * w_d);
}

namespace {

// Largest s in [0, 1] with base + s d inside [lo_i, hi_i] on every rotor i (base must be inside).
double maxScale(const Eigen::Vector4d& base, const Eigen::Vector4d& d, const Eigen::Vector4d& lo, const Eigen::Vector4d& hi) {
  double s = 1.0;
  for (int i = 0; i < 4; ++i) {
    if (d(i) > 1e-15) s = std::min(s, (hi(i) - base(i)) / d(i));
    if (d(i) < -1e-15) s = std::min(s, (lo(i) - base(i)) / d(i));
  }
  return std::clamp(s, 0.0, 1.0);
}
double maxScale(const Eigen::Vector4d& base, const Eigen::Vector4d& d, double lo, double hi) {
  return maxScale(base, d, Eigen::Vector4d::Constant(lo), Eigen::Vector4d::Constant(hi));
}

}  // namespace

Allocation allocate(const VehicleParams& v, double thrust, const Eigen::Vector3d& torque, double yaw_reserve) {
  Allocation a;
  const double lo = v.min_rotor_force, hi = v.max_rotor_force;
  const double u1 = std::clamp(std::isfinite(thrust) ? thrust : 0.0, 4.0 * lo, 4.0 * hi);
  const Eigen::Vector3d tau = torque.allFinite() ? torque : Eigen::Vector3d::Zero();
  const Eigen::Vector4d f_thrust = v.rotorForcesFromWrench(u1, Eigen::Vector3d::Zero());
  const Eigen::Vector4d f_rp = v.rotorForcesFromWrench(0.0, Eigen::Vector3d(tau.x(), tau.y(), 0.0));
  const Eigen::Vector4d f_yaw = v.rotorForcesFromWrench(0.0, Eigen::Vector3d(0.0, 0.0, tau.z()));
  a.roll_pitch_scale = maxScale(f_thrust, f_rp, lo, hi);
  const Eigen::Vector4d base = f_thrust + a.roll_pitch_scale * f_rp;
  // The yaw's band: [lo + r, hi - r], widened to where thrust and roll/pitch already put each rotor.
  const double r = std::clamp(std::isfinite(yaw_reserve) ? yaw_reserve : 0.0, 0.0, 0.25 * (hi - lo));
  const Eigen::Vector4d yaw_lo = base.cwiseMin(lo + r), yaw_hi = base.cwiseMax(hi - r);
  a.yaw_scale = maxScale(base, f_yaw, yaw_lo, yaw_hi);
  a.forces = (base + a.yaw_scale * f_yaw).cwiseMax(lo).cwiseMin(hi);
  a.saturated = u1 != thrust || a.roll_pitch_scale < 1.0 || a.yaw_scale < 1.0;
  return a;
}

VelocityEstimator::VelocityEstimator(double alpha, double beta) : alpha_(alpha), beta_(beta) {}

void VelocityEstimator::reset() {
  initialised_ = false;
  velocity_.setZero();
}

void VelocityEstimator::update(double stamp, const Eigen::Vector3d& z, const Eigen::Vector3d& a) {
  if (!z.allFinite()) return;
  acceleration_ = a.allFinite() ? a : Eigen::Vector3d::Zero();
  if (!initialised_) {
    position_ = z;
    velocity_.setZero();
    stamp_ = stamp;
    initialised_ = true;
    return;
  }
  const double dt = stamp - stamp_;
  if (!(dt > 1e-6)) return;
  const Eigen::Vector3d predicted = position_ + velocity_ * dt + 0.5 * acceleration_ * dt * dt;
  const Eigen::Vector3d residual = z - predicted;
  position_ = predicted + alpha_ * residual;
  velocity_ += acceleration_ * dt + (beta_ / dt) * residual;
  stamp_ = stamp;
}

void AttitudeEstimator::update(double dt, const Eigen::Vector3d& gyro, const Eigen::Vector3d& f_B) {
  Eigen::Vector3d w = gyro;
  const double n = f_B.norm();
  if (n > 1e-3) {
    const Eigen::Vector3d up_measured = f_B / n;                 // body frame, at rest: R^T e3
    const Eigen::Vector3d up_estimated = q_.inverse() * Eigen::Vector3d::UnitZ();
    w += gain_ * up_measured.cross(up_estimated);
  }
  propagate(dt, w);
}

void AttitudeEstimator::propagate(double dt, const Eigen::Vector3d& w) {
  const double angle = w.norm() * dt;
  if (angle > 0.0) q_ = (q_ * Eigen::Quaterniond(Eigen::AngleAxisd(angle, w.normalized()))).normalized();
}

}  // namespace quad_se3_controller
