#include "quad_se3_controller/ros_conversions.h"

#include <ros/ros.h>

#include <cmath>
#include <set>
#include <sstream>
#include <utility>
#include <vector>

#include "quad_grasp_planner/model_ros_conversions.h"

namespace quad_se3_controller {

namespace {

using quad_grasp_planner::readNumbers;
using quad_grasp_planner::readVector3;

// Takes `candidate` when it validates; else false with `what: <the problem>`.
template <class P>
bool accept(const P& candidate, const char* what, P* out, std::string* why) {
  const std::string invalid = candidate.validate();
  if (!invalid.empty()) {
    *why = std::string(what) + ": " + invalid;
    return false;
  }
  *out = candidate;
  return true;
}

}  // namespace


using quad_grasp_planner::toEigen;
using quad_grasp_planner::toVector3Msg;

namespace {

geometry_msgs::Quaternion toQuaternionMsg(const Eigen::Quaterniond& q) {
  geometry_msgs::Quaternion m;
  m.w = q.w();
  m.x = q.x();
  m.y = q.y();
  m.z = q.z();
  return m;
}

Eigen::Quaterniond toEigen(const geometry_msgs::Quaternion& m) { return Eigen::Quaterniond(m.w, m.x, m.y, m.z); }

}  // namespace

quad_grasp_msgs::AttitudeCommand toMsg(const AttitudeCommand& c, const Eigen::Quaterniond& measured) {
  quad_grasp_msgs::AttitudeCommand m;
  m.thrust = c.thrust;
  m.thrust_rate = c.thrust_rate;
  m.payload_mass = c.payload_mass;
  m.orientation = toQuaternionMsg(Eigen::Quaterniond(c.R_W_Bd));
  m.attitude_torque = toVector3Msg(c.attitude_torque_B);
  m.attitude_error = toVector3Msg(c.attitude_error_B);
  m.velocity = toVector3Msg(c.velocity_W);
  m.position = quad_grasp_planner::toPointMsg(c.position_W);
  m.position_valid = c.has_position;
  m.angular_velocity = toVector3Msg(c.omega_ref_B);
  m.angular_acceleration = toVector3Msg(c.omega_dot_ref_B);
  m.angular_jerk = toVector3Msg(c.omega_ddot_ref_B);
  m.measured_orientation = toQuaternionMsg(measured);
  return m;
}

quad_grasp_msgs::AttitudeCommand commandMsg(const BaseStationOutput& out, double now) {
  quad_grasp_msgs::AttitudeCommand m = toMsg(out.command, out.measured_attitude);
  m.header.stamp = ros::Time(out.measurement_stamp);
  m.header.frame_id = "quad/base_link";
  m.sequence = out.sequence;
  m.sent = ros::Time(now);
  return m;
}

bool mocapReceived(BaseStation* station, double now, const geometry_msgs::PoseStamped& pose) {
  const auto& o = pose.pose.orientation;
  return station->mocapReceived(now, pose.header.stamp.toSec(), quad_grasp_planner::toEigen(pose.pose.position),
                                Eigen::Quaterniond(o.w, o.x, o.y, o.z));
}

void targetEstimateReceived(BaseStation* station, const nav_msgs::Odometry& estimate) {
  const auto& v = estimate.twist.twist.linear;
  station->targetEstimateReceived(estimate.header.stamp.toSec(), quad_grasp_planner::toEigen(estimate.pose.pose.position),
                                  Eigen::Vector3d(v.x, v.y, v.z));
}

std::string trajectoryReceived(BaseStation* station, double now, const quad_grasp_msgs::GraspTrajectory& msg) {
  ReferenceTrajectory candidate;
  const std::string problem = fromMsg(msg, &candidate);
  if (!problem.empty()) return problem;
  return station->trajectoryReceived(now, msg.header.stamp.toSec(), candidate, msg.grasp_time, msg.grasp_duration,
                                     plannedTarget(msg));
}

quad_grasp_msgs::GripperCommand gripperCommandMsg(GripperAction action, double t) {
  quad_grasp_msgs::GripperCommand g;
  g.header.stamp = ros::Time(t);
  g.command = action == GripperAction::kOpen ? quad_grasp_msgs::GripperCommand::OPEN : quad_grasp_msgs::GripperCommand::CLOSE;
  return g;
}

quad_grasp_msgs::TrackingReference referenceMsg(const BaseStationOutput& out, double now) {
  quad_grasp_msgs::TrackingReference r;
  r.header.stamp = ros::Time(now);
  r.header.frame_id = "world";
  r.active = out.active;
  r.point = quad_grasp_planner::toMsg(out.reference);
  r.position_error = toVector3Msg(out.errors.position);
  r.velocity_error = toVector3Msg(out.errors.velocity);
  r.attitude_error = toVector3Msg(out.errors.attitude);
  r.target_correction = toVector3Msg(out.target_correction);
  return r;
}

AttitudeCommand fromMsg(const quad_grasp_msgs::AttitudeCommand& m, Eigen::Quaterniond* measured) {
  AttitudeCommand c;
  c.thrust = m.thrust;
  c.thrust_rate = m.thrust_rate;
  c.payload_mass = std::max(0.0, m.payload_mass);
  const Eigen::Quaterniond q = toEigen(m.orientation);
  c.R_W_Bd = q.norm() > 0.5 ? q.normalized().toRotationMatrix() : Eigen::Matrix3d::Identity();
  c.attitude_torque_B = quad_grasp_planner::toEigen(m.attitude_torque);
  c.attitude_error_B = quad_grasp_planner::toEigen(m.attitude_error);
  c.velocity_W = quad_grasp_planner::toEigen(m.velocity);
  c.position_W = quad_grasp_planner::toEigen(m.position);
  c.has_position = m.position_valid && c.position_W.allFinite();
  c.omega_ref_B = quad_grasp_planner::toEigen(m.angular_velocity);
  c.omega_dot_ref_B = quad_grasp_planner::toEigen(m.angular_acceleration);
  c.omega_ddot_ref_B = quad_grasp_planner::toEigen(m.angular_jerk);
  if (measured != nullptr) *measured = toEigen(m.measured_orientation);
  return c;
}

std::optional<PlannedTarget> plannedTarget(const quad_grasp_msgs::GraspTrajectory& msg) {
  if (!(msg.grasp_duration > 0.0) || msg.points.size() < 2) return std::nullopt;
  // The point at (or just after) the grasp instant, and the velocity over its sample interval.
  size_t k = 1;
  while (k + 1 < msg.points.size() && msg.points[k].time_from_start.toSec() < msg.grasp_time) ++k;
  const auto& a = msg.points[k - 1];
  const auto& b = msg.points[k];
  const double dt = b.time_from_start.toSec() - a.time_from_start.toSec();
  if (!(dt > 0.0)) return std::nullopt;
  PlannedTarget t;
  t.velocity = (quad_grasp_planner::toEigen(b.target_position) - quad_grasp_planner::toEigen(a.target_position)) / dt;
  t.position_at_grasp = quad_grasp_planner::toEigen(b.target_position) + t.velocity * (msg.grasp_time - b.time_from_start.toSec());
  if (!t.position_at_grasp.allFinite() || !t.velocity.allFinite()) return std::nullopt;
  return t;
}

std::string fromMsg(const quad_grasp_msgs::GraspTrajectory& msg, ReferenceTrajectory* trajectory) {
  std::vector<ReferenceSample> samples;
  samples.reserve(msg.points.size());
  for (const auto& p : msg.points) {
    ReferenceSample s;
    s.time = p.time_from_start.toSec();
    s.flat.position = quad_grasp_planner::toEigen(p.position);
    s.flat.velocity = quad_grasp_planner::toEigen(p.velocity);
    s.flat.acceleration = quad_grasp_planner::toEigen(p.acceleration);
    s.flat.jerk = quad_grasp_planner::toEigen(p.jerk);
    s.flat.snap = quad_grasp_planner::toEigen(p.snap);
    s.flat.yaw = p.yaw;
    s.flat.yaw_rate = p.yaw_rate;
    s.flat.yaw_acceleration = p.yaw_acceleration;
    s.phase = p.phase;
    samples.push_back(s);
  }
  return trajectory->set(std::move(samples));
}

std::string OnboardInbox::apply(const quad_grasp_msgs::AttitudeCommand& m, double now) {
  Eigen::Quaterniond measured;
  const AttitudeCommand cmd = fromMsg(m, &measured);
  if (!std::isfinite(cmd.thrust) || !std::isfinite(cmd.thrust_rate) || !cmd.attitude_error_B.allFinite() || !cmd.omega_ref_B.allFinite() ||
      !cmd.omega_dot_ref_B.allFinite() || !cmd.omega_ddot_ref_B.allFinite()) {
    return "ignoring a command with non-finite values";
  }
  if (last_sequence_ >= 0 && m.sequence > last_sequence_ + 1) lost_ += m.sequence - last_sequence_ - 1;
  last_sequence_ = m.sequence;
  ++commands_;
  controller_->commandReceived(now, cmd, measured, m.header.stamp.toSec());
  return "";
}

std::string OnboardInbox::received(const quad_grasp_msgs::AttitudeCommand& m) {
  if (m.deliver_at.isZero()) return apply(m, latest_imu_);
  if (m.deliver_at.toSec() < latest_imu_ - 1e-9) {
    // Lockstep should never let this happen: the command was due before the IMU sample just answered.
    std::ostringstream why;
    why << "command " << m.sequence << " due at t = " << m.deliver_at.toSec() << " s arrived after the IMU sample at "
        << latest_imu_ << " s";
    const std::string ignored = apply(m, latest_imu_);
    return ignored.empty() ? why.str() : ignored;
  }
  in_flight_.push_back(m);
  return "";
}

OnboardOutput OnboardInbox::imu(double now, const Eigen::Vector3d& gyro_B, const Eigen::Vector3d& specific_force_B,
                                std::string* warning) {
  latest_imu_ = now;
  while (!in_flight_.empty() && in_flight_.front().deliver_at.toSec() <= now + 1e-9) {
    const std::string ignored = apply(in_flight_.front(), in_flight_.front().deliver_at.toSec());
    if (!ignored.empty()) *warning = ignored;
    in_flight_.pop_front();
  }
  return controller_->update(now, gyro_B, specific_force_B);
}

bool loadGains(const quad_grasp_planner::ParamSource& pnh, ControllerGains* gains, std::string* why) {
  ControllerGains g = *gains;
  const std::pair<const char*, Eigen::Vector3d*> vectors[] = {
      {"kp", &g.kp}, {"kv", &g.kv}, {"ki", &g.ki}, {"kr", &g.kr}, {"kw", &g.kw}};
  for (const auto& [name, value] : vectors) {
    if (!readVector3(pnh, name, value, why)) return false;
  }
  return readNumbers(pnh,
                     {{"integral_limit", &g.integral_limit},
                      {"max_tilt", &g.max_tilt},
                      {"min_thrust_ratio", &g.min_thrust_ratio},
                      {"max_yaw_error", &g.max_yaw_error}},
                     why) &&
         accept(g, "controller gains", gains, why);
}

bool loadBaseStationParams(const quad_grasp_planner::ParamSource& pnh, BaseStationParams* params, std::string* why) {
  BaseStationParams p = *params;
  return readNumbers(pnh,
                     {{"rate", &p.rate},
                      {"velocity_filter_alpha", &p.velocity_filter_alpha},
                      {"velocity_filter_beta", &p.velocity_filter_beta},
                      {"max_start_distance", &p.max_start_distance},
                      {"mocap_timeout", &p.mocap_timeout},
                      {"reference_lead", &p.reference_lead},
                      {"believed_payload_mass", &p.payload_mass},
                      {"believed_motor_time_constant", &p.motor_time_constant},
                      {"closure_gain_scale", &p.closure_gain_scale},
                      {"closure_soft_lead", &p.closure_soft_lead},
                      {"snap_smoothing", &p.snap_smoothing},
                      {"max_splice_position_jump", &p.max_splice_position_jump},
                      {"max_splice_velocity_jump", &p.max_splice_velocity_jump},
                      {"target_feedback_lead", &p.target_feedback_lead},
                      {"max_target_correction", &p.max_target_correction},
                      {"target_estimate_timeout", &p.target_estimate_timeout}},
                     why) &&
         accept(p, "base station", params, why);
}

bool loadTargetEstimatorParams(const quad_grasp_planner::ParamSource& pnh, TargetEstimatorParams* params, std::string* why) {
  TargetEstimatorParams p = *params;
  return readNumbers(pnh,
                     {{"target_estimator/position_noise", &p.position_noise},
                      {"target_estimator/acceleration_noise", &p.acceleration_noise},
                      {"target_estimator/initial_velocity_std", &p.initial_velocity_std},
                      {"target_estimator/max_innovation", &p.max_innovation},
                      {"target_estimator/timeout", &p.timeout}},
                     why) &&
         accept(p, "target estimator", params, why);
}

nav_msgs::Odometry toOdometryMsg(const TargetEstimate& e, const std::string& frame_id, const std::string& child_frame_id) {
  nav_msgs::Odometry m;
  m.header.stamp = ros::Time(e.stamp);
  m.header.frame_id = frame_id;
  m.child_frame_id = child_frame_id;  // axes parallel to frame_id's: the twist is in world axes
  m.pose.pose.position.x = e.position.x();
  m.pose.pose.position.y = e.position.y();
  m.pose.pose.position.z = e.position.z();
  m.pose.pose.orientation.w = 1.0;
  m.twist.twist.linear.x = e.velocity.x();
  m.twist.twist.linear.y = e.velocity.y();
  m.twist.twist.linear.z = e.velocity.z();
  for (int i = 0; i < 3; ++i) {
    m.pose.covariance[7 * i] = e.position_variance(i);
    m.twist.covariance[7 * i] = e.velocity_variance(i);
  }
  for (int i = 3; i < 6; ++i) m.pose.covariance[7 * i] = m.twist.covariance[7 * i] = -1.0;  // no orientation
  return m;
}

bool loadOnboardParams(const quad_grasp_planner::ParamSource& pnh, OnboardParams* params, std::string* why) {
  OnboardParams p = *params;
  return readNumbers(pnh,
                     {{"command_timeout", &p.command_timeout},
                      {"failsafe_descent_rate", &p.failsafe_descent_rate},
                      {"failsafe_velocity_gain", &p.failsafe_velocity_gain},
                      {"failsafe_attitude_gain_scale", &p.failsafe_attitude_gain_scale},
                      {"failsafe_landed_speed", &p.failsafe_landed_speed},
                      {"failsafe_landed_time", &p.failsafe_landed_time},
                      {"failsafe_horizontal_gain", &p.failsafe_horizontal_gain},
                      {"failsafe_max_tilt", &p.failsafe_max_tilt},
                      {"failsafe_integral_time", &p.failsafe_integral_time},
                      {"failsafe_integral_limit", &p.failsafe_integral_limit},
                      {"believed_motor_time_constant", &p.motor_time_constant},
                      {"motor_lead_filter", &p.motor_lead_filter},
                      {"thrust_preview", &p.thrust_preview},
                      {"torque_preview", &p.torque_preview},
                      {"yaw_torque_preview", &p.yaw_torque_preview},
                      {"yaw_reserve", &p.yaw_reserve},
                      {"accel_correction_gain", &p.accel_correction_gain},
                      {"failsafe_ground_height", &p.failsafe_ground_height}},
                     why) &&
         accept(p, "onboard", params, why);
}

std::vector<std::string> warnUnknownControllerKeys(const quad_grasp_planner::ParamSource& pnh, const char* node) {
  static const std::set<std::string> known = {
      // gains (both nodes)
      "kp", "kv", "ki", "kr", "kw", "integral_limit", "max_tilt", "min_thrust_ratio", "max_yaw_error",
      // base station
      "rate", "velocity_filter_alpha", "velocity_filter_beta", "max_start_distance", "mocap_timeout", "reference_lead",
      "believed_payload_mass", "closure_gain_scale", "closure_soft_lead", "snap_smoothing", "max_splice_position_jump",
      "max_splice_velocity_jump", "target_feedback_lead", "max_target_correction", "target_estimate_timeout",
      // onboard
      "command_timeout", "failsafe_descent_rate", "failsafe_velocity_gain", "failsafe_attitude_gain_scale", "failsafe_landed_speed", "failsafe_landed_time",
      "failsafe_horizontal_gain", "failsafe_max_tilt", "failsafe_integral_time", "failsafe_integral_limit",
      "believed_motor_time_constant", "motor_lead_filter",
      "thrust_preview", "torque_preview", "yaw_torque_preview", "yaw_reserve",
      "accel_correction_gain", "failsafe_ground_height",
      // target tracker
      "target_estimator/position_noise", "target_estimator/acceleration_noise", "target_estimator/initial_velocity_std",
      "target_estimator/max_innovation", "target_estimator/timeout"};
  return quad_grasp_planner::warnUnknownKeys(pnh, known, node);
}

}  // namespace quad_se3_controller
