#include "quad_se3_controller/base_station.h"

#include <algorithm>
#include <cmath>

#include "quad_grasp_planner/flat_map.h"

namespace quad_se3_controller {

namespace qgp = quad_grasp_planner;

std::string BaseStationParams::validate() const {
  if (!(rate > 0.0)) return "rate must be > 0 Hz";
  if (!(velocity_filter_alpha > 0.0 && velocity_filter_alpha <= 1.0)) return "velocity_filter_alpha must be in (0, 1]";
  if (!(velocity_filter_beta > 0.0 && velocity_filter_beta < 2.0)) return "velocity_filter_beta must be in (0, 2)";
  if (!(max_start_distance >= 0.0)) return "max_start_distance must be >= 0 m";
  if (!(mocap_timeout > 0.0)) return "mocap_timeout must be > 0 s";
  if (!std::isfinite(reference_lead) || reference_lead < 0.0) return "reference_lead must be >= 0 s";
  if (!(payload_mass >= 0.0)) return "payload_mass must be >= 0 kg";
  if (!(closure_gain_scale >= 0.0 && closure_gain_scale <= 1.0)) return "closure_gain_scale must be in [0, 1]";
  if (!(closure_soft_lead >= 0.0)) return "closure_soft_lead must be >= 0 s";
  if (!(snap_smoothing >= 0.0)) return "snap_smoothing must be >= 0 s";
  return "";
}

double closureGainScale(double t, double grasp_time, double grasp_duration, double soft_lead, double scale) {
  if (!(grasp_duration > 0.0) || t > grasp_time + grasp_duration) return 1.0;
  const double s = soft_lead > 0.0 ? std::clamp((t - grasp_time + soft_lead) / soft_lead, 0.0, 1.0)
                                   : (t >= grasp_time ? 1.0 : 0.0);
  return 1.0 + (scale - 1.0) * s * s * (3.0 - 2.0 * s);
}

BaseStation::BaseStation(const VehicleParams& vehicle, const ControllerGains& gains, const BaseStationParams& params)
    : vehicle_(vehicle),
      params_(params),
      controller_(vehicle, gains),
      estimator_(params.velocity_filter_alpha, params.velocity_filter_beta),
      last_thrust_(vehicle.mass * vehicle.gravity) {}

bool BaseStation::mocapReceived(double now, double stamp, const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  if (!p.allFinite() || !q.coeffs().allFinite() || q.norm() < 0.5 || !std::isfinite(stamp)) return false;
  // Known acceleration: the last commanded thrust along the measured z_B, minus gravity, for the mass
  // flown (with the payload while the gripper holds it: with the empty vehicle's mass the filter saw a
  // phantom m_p g / m upward and its velocity estimate a bias that held the vehicle 10 mm off).
  const double mass = vehicle_.mass + (holding_ ? params_.payload_mass : 0.0);
  const Eigen::Vector3d a = (last_thrust_ / mass) * (q.normalized() * Eigen::Vector3d::UnitZ()) -
                            vehicle_.gravity * Eigen::Vector3d::UnitZ();
  estimator_.update(stamp, p, estimator_.initialised() ? a : Eigen::Vector3d::Zero());
  attitude_ = q.normalized();
  last_mocap_arrival_ = now;
  if (!hold_) {
    double yaw = 0.0;
    qgp::flatYawFromRotation(attitude_.toRotationMatrix(), &yaw);
    hold_ = ReferenceTrajectory::hold(p, yaw);
  }
  return true;
}

bool BaseStation::gripperStateReceived(bool holding) {
  if (holding == holding_) return false;
  holding_ = holding;
  controller_.setPayload(holding ? params_.payload_mass : 0.0);
  return true;
}

std::string BaseStation::trajectoryReceived(double now, double start, const ReferenceTrajectory& trajectory,
                                            double grasp_time, double grasp_duration) {
  if (trajectory.empty()) return "it has no points";
  if (!estimator_.initialised()) return "no motion-capture pose yet";
  const double distance = (trajectory.front().flat.position - estimator_.position()).norm();
  if (distance > params_.max_start_distance) {
    return "it starts " + std::to_string(distance) + " m from the vehicle (limit " +
           std::to_string(params_.max_start_distance) + " m)";
  }
  trajectory_ = trajectory;
  trajectory_start_ = start > 0.0 ? start : now;
  grasp_time_ = grasp_time;
  grasp_duration_ = grasp_duration;
  grasp_pending_ = grasp_duration > 0.0;
  return "";
}

std::optional<double> BaseStation::gripperActionTime() const {
  if (!grasp_pending_) return std::nullopt;
  return trajectory_start_ + grasp_time_;
}

std::optional<GripperAction> BaseStation::takeGripperAction(double now) {
  const std::optional<double> due = gripperActionTime();
  if (!due || now < *due - 1e-9) return std::nullopt;  // a timer set for the instant may round below it
  grasp_pending_ = false;
  return holding_ ? GripperAction::kOpen : GripperAction::kClose;
}

std::optional<BaseStationOutput> BaseStation::update(double now) {
  if (!estimator_.initialised() || !hold_) return std::nullopt;
  stale_ = now - last_mocap_arrival_ > params_.mocap_timeout;
  if (stale_) return std::nullopt;
  BaseStationOutput out;
  int phase = 0;
  qgp::FlatOutput ref = *hold_;
  double t_rel = 0.0;
  if (!trajectory_.empty()) {
    t_rel = now - trajectory_start_ + params_.reference_lead;
    // Before its start: its first point, held.
    ref = trajectory_.atSmoothed(t_rel, params_.snap_smoothing, &out.active, &phase);
  }
  controller_.setPositionGainScale(
      out.active ? closureGainScale(t_rel, grasp_time_, grasp_duration_, params_.closure_soft_lead,
                                    params_.closure_gain_scale)
                 : 1.0);
  // State and reference for the instant the command takes effect (now + the link's mean delay), from
  // the pose's own capture stamp.
  MocapState state;
  state.position = estimator_.positionAt(now + params_.reference_lead);
  state.velocity = estimator_.velocityAt(now + params_.reference_lead);
  state.R_W_B = attitude_.toRotationMatrix();
  out.command = controller_.update(state, ref, last_update_ > 0.0 ? now - last_update_ : 0.0, &out.errors);
  last_update_ = now;
  last_thrust_ = out.command.thrust;
  out.measured_attitude = attitude_;
  out.measurement_stamp = estimator_.stamp();
  out.sequence = sequence_++;
  out.reference.time = t_rel;
  out.reference.flat = ref;
  out.reference.phase = static_cast<qgp::Phase>(phase);
  return out;
}

}  // namespace quad_se3_controller
