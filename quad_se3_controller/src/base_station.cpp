#include "quad_se3_controller/base_station.h"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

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
  if (!(motor_time_constant >= 0.0)) return "believed_motor_time_constant must be >= 0 s";
  if (!(closure_gain_scale >= 0.0 && closure_gain_scale <= 1.0)) return "closure_gain_scale must be in [0, 1]";
  if (!(closure_soft_lead >= 0.0)) return "closure_soft_lead must be >= 0 s";
  if (!(snap_smoothing >= 0.0)) return "snap_smoothing must be >= 0 s";
  if (!(max_splice_position_jump >= 0.0)) return "max_splice_position_jump must be >= 0 m";
  if (!(max_splice_velocity_jump >= 0.0)) return "max_splice_velocity_jump must be >= 0 m/s";
  if (!(target_feedback_lead >= 0.0)) return "target_feedback_lead must be >= 0 s (0: off)";
  if (!(max_target_correction >= 0.0)) return "max_target_correction must be >= 0 m";
  if (!(target_estimate_timeout > 0.0)) return "target_estimate_timeout must be > 0 s";
  return "";
}

double closureGainScale(double t, double grasp_time, double grasp_duration, double soft_lead, double scale) {
  if (!(grasp_duration > 0.0) || t > grasp_time + grasp_duration) return 1.0;
  const double s = soft_lead > 0.0 ? std::clamp((t - grasp_time + soft_lead) / soft_lead, 0.0, 1.0)
                                   : (t >= grasp_time ? 1.0 : 0.0);
  return 1.0 + (scale - 1.0) * s * s * (3.0 - 2.0 * s);
}

double targetFeedbackWeight(double t, double tg, double tgd, double lead, double d[3]) {
  d[0] = d[1] = d[2] = 0.0;
  if (!(lead > 0.0) || t <= tg - lead || t >= tg + tgd + lead) return 0.0;
  if (t >= tg && t <= tg + tgd) return 1.0;
  // Quintic smoothstep s(x) = 10x^3 - 15x^4 + 6x^5 on the rise, mirrored on the fall.
  const bool rise = t < tg;
  const double x = rise ? (t - (tg - lead)) / lead : 1.0 - (t - (tg + tgd)) / lead;
  const double sign = rise ? 1.0 : -1.0;
  d[0] = sign * 30.0 * x * x * (1.0 - x) * (1.0 - x) / lead;
  d[1] = (60.0 * x - 180.0 * x * x + 120.0 * x * x * x) / (lead * lead);
  d[2] = sign * (60.0 - 360.0 * x + 360.0 * x * x) / (lead * lead * lead);
  return x * x * x * (10.0 - 15.0 * x + 6.0 * x * x);
}

BaseStation::BaseStation(const VehicleParams& vehicle, const ControllerGains& gains, const BaseStationParams& params)
    : vehicle_(vehicle),
      params_(params),
      controller_(vehicle, gains),
      estimator_(params.velocity_filter_alpha, params.velocity_filter_beta) {}

bool BaseStation::mocapReceived(double now, double stamp, const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  if (!p.allFinite() || !q.coeffs().allFinite() || q.norm() < 0.5 || !std::isfinite(stamp)) return false;
  // Known acceleration: the thrust that acted at the capture instant along the measured z_B, minus
  // gravity, for the mass flown (with the payload while the gripper holds it: with the empty vehicle's
  // mass the filter saw a phantom m_p g / m upward and its velocity estimate a bias that held the vehicle
  // 10 mm off).
  const double mass = vehicle_.mass + (holding_ ? params_.payload_mass : 0.0);
  const Eigen::Vector3d a = (thrustActingAt(stamp) / mass) * (q.normalized() * Eigen::Vector3d::UnitZ()) -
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

double BaseStation::thrustActingAt(double t) const {
  // The last command to act at or before t, carried forward with its rate as the onboard loop carries it
  // (the poses are 8 ms old, the commands act 11 ms after they are sent: the last command sent acts 19 ms
  // after the last pose was captured, and in a pull-up's thrust ramp that was 1 m/s^2 of phantom
  // acceleration in the filter, a velocity bias the vertical channel lagged by).
  for (auto c = sent_thrust_.rbegin(); c != sent_thrust_.rend(); ++c) {
    if (c->acting <= t) return c->thrust + c->rate * std::min(t - c->acting, 1.0 / params_.rate);
  }
  return sent_thrust_.empty() ? vehicle_.mass * vehicle_.gravity : sent_thrust_.front().thrust;
}

bool BaseStation::gripperStateReceived(bool holding, double stamp) {
  // A state captured before the station's own last gripper action says nothing about its outcome (it
  // was in flight when the gripper was commanded): a place is not re-loaded by one.
  if (stamp <= last_action_) return false;
  if (holding == holding_) return false;
  holding_ = holding;
  controller_.setPayload(holding ? params_.payload_mass : 0.0);
  return true;
}

std::string BaseStation::trajectoryReceived(double now, double start, const ReferenceTrajectory& trajectory,
                                            double grasp_time, double grasp_duration,
                                            const std::optional<PlannedTarget>& target) {
  if (trajectory.empty()) return "it has no points";
  if (!estimator_.initialised()) return "no motion-capture pose yet";
  promoteSplice(now);
  Plan plan{trajectory, start > 0.0 ? start : now, grasp_time, grasp_duration, target};
  const bool splice = !trajectory_.empty() && start > 0.0 && plan.start >= trajectory_start_ &&
                      plan.start <= trajectory_start_ + trajectory_.duration();
  if (splice) {
    std::ostringstream why;
    if (plan.start <= now) {
      why << "a splice at t = " << plan.start << " s, which has passed (now " << now << " s)";
      return why.str();
    }
    // Splices waiting for their instant that start at or after this one are superseded by it; it must
    // start on the reference that will be flown at its instant (an earlier waiting splice, or the tracked).
    while (!pending_.empty() && pending_.back().start >= plan.start - 1e-9) pending_.pop_back();
    const qgp::FlatOutput tracked = flatAt(plan.start);
    const qgp::FlatOutput& first = trajectory.front().flat;
    const double dp = (first.position - tracked.position).norm(), dv = (first.velocity - tracked.velocity).norm();
    if (dp > params_.max_splice_position_jump || dv > params_.max_splice_velocity_jump) {
      why << std::fixed << std::setprecision(1) << "a splice at t = " << plan.start << " s that jumps " << 1e3 * dp
          << " mm and " << 1e2 * dv
          << " cm/s from the tracked reference (limits " << 1e3 * params_.max_splice_position_jump << " mm, "
          << 1e2 * params_.max_splice_velocity_jump << " cm/s)";
      return why.str();
    }
    pending_.push_back(plan);
    ++splices_;
    return "";
  }
  const double distance = (trajectory.front().flat.position - estimator_.position()).norm();
  if (distance > params_.max_start_distance) {
    return "it starts " + std::to_string(distance) + " m from the vehicle (limit " +
           std::to_string(params_.max_start_distance) + " m)";
  }
  pending_.clear();
  previous_.reset();
  track(plan);
  return "";
}

void BaseStation::track(const Plan& plan) {
  trajectory_ = plan.trajectory;
  trajectory_start_ = plan.start;
  grasp_time_ = plan.grasp_time;
  grasp_duration_ = plan.grasp_duration;
  grasp_pending_ = plan.grasp_duration > 0.0;
  planned_target_ = plan.target;
  // Picks only: a place releases the target it holds (once open, the estimate sees it where it was let go).
  feedback_on_ = plan.target && plan.grasp_duration > 0.0 && !holding_;
  releases_ = holding_ && plan.grasp_duration > 0.0;
}

bool BaseStation::targetEstimateReceived(double stamp, const Eigen::Vector3d& position, const Eigen::Vector3d& velocity) {
  if (!std::isfinite(stamp) || !position.allFinite() || !velocity.allFinite()) return false;
  target_estimate_.stamp = stamp;
  target_estimate_.position = position;
  target_estimate_.velocity = velocity;
  return true;
}

void BaseStation::correctForTarget(double t, qgp::FlatOutput* ref) {
  Eigen::Vector3d shift = Eigen::Vector3d::Zero();  // this tick's correction of the position reference
  const double tg = trajectory_start_ + grasp_time_;
  double d[3] = {0.0, 0.0, 0.0};
  const double w = feedback_on_ ? targetFeedbackWeight(t, tg, grasp_duration_, params_.target_feedback_lead, d) : 0.0;
  if (w == 0.0 && d[0] == 0.0 && t <= tg) {
    correction_.setZero();
    correction_rate_.setZero();
  } else if (feedback_on_) {
    // Until the closure ends, and while the target is free (not in a place, not once held) and seen: the
    // predicted miss; otherwise the last one, held.
    const bool fresh = target_estimate_.stamp >= 0.0 && t - target_estimate_.stamp <= params_.target_estimate_timeout;
    if (t <= tg + grasp_duration_ && !holding_ && fresh) {
      const PlannedTarget& p = *planned_target_;
      correction_ = target_estimate_.position + target_estimate_.velocity * (t - target_estimate_.stamp) -
                    (p.position_at_grasp + p.velocity * (t - tg));
      correction_rate_ = target_estimate_.velocity - p.velocity;
      const double norm = correction_.norm();
      if (norm > params_.max_target_correction) {
        const double scale = params_.max_target_correction / norm;
        correction_ *= scale;
        correction_rate_ *= scale;
      }
    } else if (t > tg + grasp_duration_) {
      correction_rate_.setZero();
    }
    // r + w c: its derivatives by the product rule (c'' = 0).
    shift = w * correction_;
    ref->position += shift;
    ref->velocity += w * correction_rate_ + d[0] * correction_;
    ref->acceleration += 2.0 * d[0] * correction_rate_ + d[1] * correction_;
    ref->jerk += 3.0 * d[1] * correction_rate_ + d[2] * correction_;
  }
  // A splice replaces the plan, and with it the target path the correction is measured from (the new
  // plan was made from the estimate, so its miss is about nought): the correction the old plan had
  // reached is carried over and taken back as the new one's weight rises, reaching none at t_g, so
  // the reference has no step. The new plan's body path already heads for the new meeting point.
  if (residual_pending_) {
    residual_pending_ = false;
    residual_ = last_shift_ - shift;
    residual_weight_ = w;
    residual_active_ = residual_.norm() > 0.0 && w < 1.0 - 1e-6 && t < tg;
  }
  if (residual_active_) {
    if (t >= tg) {
      residual_active_ = false;
    } else {
      const double k = 1.0 / (1.0 - residual_weight_);  // (1 - w(t)) k: 1 at the splice, 0 at t_g
      const Eigen::Vector3d r = residual_ * (1.0 - w) * k;
      ref->position += r;
      ref->velocity -= residual_ * d[0] * k;
      ref->acceleration -= residual_ * d[1] * k;
      ref->jerk -= residual_ * d[2] * k;
      shift += r;
    }
  }
  applied_correction_ = shift;
  last_shift_ = shift;
}

void BaseStation::promoteSplice(double now) {
  while (!pending_.empty() && now + params_.reference_lead >= pending_.front().start - 1e-9) {
    previous_ = Plan{trajectory_, trajectory_start_, grasp_time_, grasp_duration_, planned_target_};
    track(pending_.front());
    residual_pending_ = true;  // the target feedback carries its correction over (correctForTarget)
    pending_.pop_front();
  }
}

qgp::FlatOutput BaseStation::flatAt(double t) const {
  for (auto p = pending_.rbegin(); p != pending_.rend(); ++p) {
    if (t >= p->start) return p->trajectory.at(t - p->start);
  }
  if (previous_ && t < trajectory_start_) return previous_->trajectory.at(t - previous_->start);
  return trajectory_.at(t - trajectory_start_);
}

qgp::FlatOutput BaseStation::referenceAt(double t, bool* active, int* phase) const {
  qgp::FlatOutput f = trajectory_.at(t - trajectory_start_, active, phase);
  const double h = params_.snap_smoothing;
  if (!(h > 0.0)) return f;
  const qgp::FlatOutput before = flatAt(t - h), after = flatAt(t + h);
  f.snap = (after.jerk - before.jerk) / (2.0 * h);
  f.yaw_acceleration = (after.yaw_rate - before.yaw_rate) / (2.0 * h);
  return f;
}

std::optional<double> BaseStation::gripperActionTime() const {
  // Re-armed for the last waiting splice that has a closure (a departure leg, spliced after the closure,
  // has none: the grasp of the plan before it stays armed).
  for (auto p = pending_.rbegin(); p != pending_.rend(); ++p) {
    if (p->grasp_duration > 0.0) return p->start + p->grasp_time;
  }
  if (!grasp_pending_) return std::nullopt;
  return trajectory_start_ + grasp_time_;
}

bool BaseStation::gripperActionDue(double now) const {
  const std::optional<double> due = gripperActionTime();
  return due && now >= *due - 1e-9;  // a timer set for the instant may round below it
}

bool BaseStation::controlTickDue(double now) {
  if (now < next_tick_ - 1e-9) return false;
  const double period = 1.0 / params_.rate;
  next_tick_ = (std::floor(now / period + 1e-6) + 1.0) * period;
  return true;
}

double BaseStation::nextInstant() const {
  const std::optional<double> due = gripperActionTime();
  return due ? std::min(next_tick_, *due) : next_tick_;
}

std::optional<GripperAction> BaseStation::takeGripperAction(double now) {
  promoteSplice(now);
  if (!gripperActionDue(now)) return std::nullopt;
  grasp_pending_ = false;
  last_action_ = now;
  if (!holding_) return GripperAction::kClose;  // a pick: loaded once the gripper reports holding
  // A place: the target leaves as the gripper opens, now. Waiting for the gripper's report, and then
  // for a command to cross the link, flew the onboard loop with the loaded model (the thrust's moment
  // about a centre of mass 2.6 cm off O_B) for 20-40 ms after the release.
  holding_ = false;
  controller_.setPayload(0.0);
  return GripperAction::kOpen;
}

std::optional<BaseStationOutput> BaseStation::update(double now) {
  if (!estimator_.initialised() || !hold_) return std::nullopt;
  const bool was_stale = stale_;
  stale_ = now - last_mocap_arrival_ > params_.mocap_timeout;
  went_stale_ = stale_ && !was_stale;
  if (stale_) return std::nullopt;
  promoteSplice(now);
  BaseStationOutput out;
  int phase = 0;
  qgp::FlatOutput ref = *hold_, uncorrected = *hold_;  // the plan's reference, before the target's correction
  double t_rel = 0.0;
  if (!trajectory_.empty()) {
    t_rel = now - trajectory_start_ + params_.reference_lead;
    // Before its start: its first point, held.
    ref = referenceAt(now + params_.reference_lead, &out.active, &phase);
    applied_correction_.setZero();
    uncorrected = ref;
    if (out.active) correctForTarget(now + params_.reference_lead, &ref);
  }
  controller_.setPositionGainScale(
      out.active ? closureGainScale(t_rel, grasp_time_, grasp_duration_, params_.closure_soft_lead,
                                    params_.closure_gain_scale)
                 : 1.0);
  // State and reference for the instant the command takes effect (now + the link's mean delay), from
  // the pose's own capture stamp.
  MocapState state;
  const double acting = now + params_.reference_lead, measured = estimator_.stamp(), ahead = acting - measured;
  state.position = estimator_.positionAt(acting);
  state.velocity = estimator_.velocityAt(acting);
  state.R_W_B = attitude_.toRotationMatrix();
  if (!trajectory_.empty() && ahead > 0.0) {
    // The filter carries the pose forward with the acceleration it knows (the last thrust along the
    // measured z_B), held over the ~20 ms from capture to actuation, while a maneuver's jerk changes it.
    // The vehicle follows the reference, so the reference's own change of acceleration over that span is
    // added (in process, 20 seeds x 6 scenarios: closure error p95 lower in four of six, RMS in all six).
    const qgp::FlatOutput a = flatAt(measured), b = flatAt(acting);
    state.position += b.position - a.position - a.velocity * ahead - 0.5 * a.acceleration * ahead * ahead;
    state.velocity += b.velocity - a.velocity - a.acceleration * ahead;
    // And the attitude, for the thrust's direction: the measured one turned by the reference's own
    // rotation over the span (in process, 5 seeds x 8 scenarios: closure max 13.2 -> 4.9 mm in
    // pick_and_place, 10.0 -> 5.7 mm at the thesis' 7.4; README, "Notes on the mathematics and the control").
    qgp::VehicleState at_measured, at_acting;
    if (qgp::flatToState(vehicle_, a, &at_measured) == qgp::FlatMapStatus::kOk &&
        qgp::flatToState(vehicle_, b, &at_acting) == qgp::FlatMapStatus::kOk) {
      state.has_acting_attitude = true;
      state.R_W_B_acting = state.R_W_B * at_measured.R_W_B.transpose() * at_acting.R_W_B;
    }
  }
  // A place releases the payload at the gripper's instant, and the rotors take the payload's moment off
  // with their lag (the onboard lead-lag restarts at a payload step rather than amplify it): rising
  // first-order from the command that leaves it out, the moment then held too little before the release
  // makes up for the moment still held after it when that command acts one motor time constant early.
  // The command acts over [acting, acting + period]: the nearest one leaves it out. (Waiting for the
  // gripper's report, and for a command to cross the link, swung the gripper by up to 40 mm in the
  // place's closure: README, "Releasing a payload".)
  if (holding_) {
    const std::optional<double> release = gripperActionTime();
    const bool released = release && acting + 0.5 / params_.rate >= *release - params_.motor_time_constant;
    controller_.setPayload(released ? 0.0 : params_.payload_mass);
  }
  // The plan's yaw torque across a payload change: a pick's departure is planned loaded from the closure's
  // end, a place's approach up to its release (t_g); the snap smoothing's window mixes the two phases, and
  // the payload their yaw torques are taken with is blended by the share of the window each covers.
  double plan_payload = -1.0;
  if (!trajectory_.empty() && params_.snap_smoothing > 0.0 && grasp_duration_ > 0.0) {
    const double h = params_.snap_smoothing;
    const double change = trajectory_start_ + grasp_time_ + (releases_ ? 0.0 : grasp_duration_);
    const double after = std::clamp((acting + h - change) / (2.0 * h), 0.0, 1.0);  // the window's share past it
    if (after > 0.0 && after < 1.0) plan_payload = params_.payload_mass * (releases_ ? 1.0 - after : after);
  }
  controller_.setPlanPayload(plan_payload);
  out.command = controller_.update(state, ref, last_update_ > 0.0 ? now - last_update_ : 0.0, &out.errors);
  last_update_ = now;
  // The reference's angular acceleration over the period to the next command, as a rate the onboard loop
  // carries it forward with (a fast transfer's reverses by 30-90 rad/s^2 within 40 ms: held for a packet,
  // the torque's feed-forward lagged the plan's by half of it, README "Notes on the mathematics and the
  // control"). The plan's own, in the body frame the command's rates are in.
  if (out.active) {
    const double period = 1.0 / params_.rate;
    qgp::VehicleState now_state, next_state;
    if (qgp::flatToState(vehicle_, uncorrected, &now_state) == qgp::FlatMapStatus::kOk &&
        qgp::flatToState(vehicle_, referenceAt(acting + period, nullptr, nullptr), &next_state) == qgp::FlatMapStatus::kOk) {
      const Eigen::Matrix3d& R_acting = state.has_acting_attitude ? state.R_W_B_acting : state.R_W_B;
      out.command.omega_ddot_ref_B =
          R_acting.transpose() * out.command.R_W_Bd * (next_state.omega_dot_B - now_state.omega_dot_B) / period;
    }
  }
  // The commands' acting instants, for the velocity filter's known acceleration at a pose's capture.
  sent_thrust_.push_back({acting, out.command.thrust, out.command.thrust_rate});
  while (sent_thrust_.size() > kSentThrusts) sent_thrust_.pop_front();
  out.measured_attitude = attitude_;
  out.measurement_stamp = estimator_.stamp();
  out.sequence = sequence_++;
  out.reference.time = t_rel;
  out.reference.flat = ref;
  out.reference.phase = static_cast<qgp::Phase>(phase);
  out.target_correction = applied_correction_;
  return out;
}

}  // namespace quad_se3_controller
