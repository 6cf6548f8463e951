#include "quad_grasp_planner/ros_conversions.h"

#include <Eigen/Geometry>
#include <vector>

namespace quad_grasp_planner {

Eigen::Vector3d toEigen(const geometry_msgs::Point& p) { return Eigen::Vector3d(p.x, p.y, p.z); }
Eigen::Vector3d toEigen(const geometry_msgs::Vector3& v) { return Eigen::Vector3d(v.x, v.y, v.z); }

geometry_msgs::Point toPointMsg(const Eigen::Vector3d& p) {
  geometry_msgs::Point m;
  m.x = p.x();
  m.y = p.y();
  m.z = p.z();
  return m;
}

geometry_msgs::Vector3 toVector3Msg(const Eigen::Vector3d& v) {
  geometry_msgs::Vector3 m;
  m.x = v.x();
  m.y = v.y();
  m.z = v.z();
  return m;
}

FlatBoundary fromMsg(const quad_grasp_msgs::FlatState& msg) {
  FlatBoundary b;
  b.position = toEigen(msg.position);
  b.velocity = toEigen(msg.velocity);
  b.acceleration = toEigen(msg.acceleration);
  b.jerk = toEigen(msg.jerk);
  b.yaw = msg.yaw;
  b.yaw_rate = msg.yaw_rate;
  return b;
}

quad_grasp_msgs::FlatState toFlatStateMsg(const FlatBoundary& b) {
  quad_grasp_msgs::FlatState m;
  m.position = toPointMsg(b.position);
  m.velocity = toVector3Msg(b.velocity);
  m.acceleration = toVector3Msg(b.acceleration);
  m.jerk = toVector3Msg(b.jerk);
  m.yaw = b.yaw;
  m.yaw_rate = b.yaw_rate;
  return m;
}

quad_grasp_msgs::FlatState toFlatStateMsg(const FlatOutput& f) {
  return toFlatStateMsg(FlatBoundary::fromFlatOutput(f));
}

bool fromMsg(const quad_grasp_msgs::ClosureParameters& msg, const std::string& fallback_class,
             ClosureParams* p, std::string* why) {
  std::string cls = msg.closure_class;
  if (cls.empty()) cls = (fallback_class.empty() || fallback_class == "auto") ? "horizontal" : fallback_class;
  if (!parseClosureClass(cls, &p->closure_class)) {
    *why = "unknown guess.closure_class '" + cls + "' (expected horizontal or vertical)";
    return false;
  }
  p->zeta = msg.zeta;
  p->xi = msg.xi;
  p->xi_rate = msg.xi_rate;
  p->duration = msg.duration;
  p->direction = msg.direction < 0 ? -1 : 1;
  return true;
}

quad_grasp_msgs::ClosureParameters toMsg(const ClosureParams& p) {
  quad_grasp_msgs::ClosureParameters m;
  m.closure_class = toString(p.closure_class);
  m.zeta = p.zeta;
  m.xi = p.xi;
  m.xi_rate = p.xi_rate;
  m.duration = p.duration;
  m.direction = static_cast<int8_t>(p.direction);
  return m;
}

bool fromMsg(const quad_grasp_msgs::PlanGrasp::Request& msg, PlanRequest* r, std::string* why) {
  r->initial = fromMsg(msg.initial);
  r->final = fromMsg(msg.final);
  r->target_position = toEigen(msg.target_position);
  r->target_velocity = toEigen(msg.target_velocity);
  r->closure_class = msg.closure_class;
  r->mode = msg.mode;
  r->min_grasp_duration = msg.min_grasp_duration;
  r->sample_period = msg.sample_period;
  r->approach_payload_mass = msg.approach_payload_mass;
  r->depart_payload_mass = msg.depart_payload_mass;
  // A global request may leave the guess empty (all zeros): then it has no guess to refine.
  const bool empty_guess = msg.guess.closure_class.empty() && msg.guess.duration == 0.0 &&
                           msg.guess.zeta == 0.0 && msg.guess.xi == 0.0 && msg.guess.xi_rate == 0.0;
  if (empty_guess && (msg.mode.empty() || msg.mode == "global")) {
    r->guess.duration = 0.0;
    return true;
  }
  return fromMsg(msg.guess, msg.closure_class, &r->guess, why);
}

quad_grasp_msgs::TrajectoryPoint toMsg(const TrajectorySample& s) {
  quad_grasp_msgs::TrajectoryPoint p;
  p.time_from_start = ros::Duration(s.time);
  p.position = toPointMsg(s.flat.position);
  p.velocity = toVector3Msg(s.flat.velocity);
  p.acceleration = toVector3Msg(s.flat.acceleration);
  p.jerk = toVector3Msg(s.flat.jerk);
  p.snap = toVector3Msg(s.flat.snap);
  p.yaw = s.flat.yaw;
  p.yaw_rate = s.flat.yaw_rate;
  p.yaw_acceleration = s.flat.yaw_acceleration;
  const Eigen::Quaterniond q(s.state.R_W_B);
  p.orientation.w = q.w();
  p.orientation.x = q.x();
  p.orientation.y = q.y();
  p.orientation.z = q.z();
  p.angular_velocity = toVector3Msg(s.state.omega_B);
  p.angular_acceleration = toVector3Msg(s.state.omega_dot_B);
  p.thrust = s.state.thrust;
  p.torque = toVector3Msg(s.state.torque_B);
  for (int i = 0; i < 4; ++i) p.rotor_forces[i] = s.state.rotor_forces(i);
  p.gripper_position = toPointMsg(s.gripper_position);
  p.target_position = toPointMsg(s.target_position);
  p.phase = static_cast<uint8_t>(s.phase);
  return p;
}

void toMsg(const PlanResult& plan, quad_grasp_msgs::PlanGrasp::Response* res) {
  res->success = plan.success;
  res->message = plan.message;
  res->planning_time = plan.planning_time;
  if (!plan.success) return;
  quad_grasp_msgs::GraspTrajectory& t = res->trajectory;
  t.header.frame_id = "world";
  t.header.stamp = ros::Time(0);
  t.sample_period = plan.sample_period;
  t.grasp_time = plan.graspTime();
  t.grasp_duration = plan.grasp_duration;
  t.duration = plan.totalDuration();
  t.points.reserve(plan.samples.size());
  for (const TrajectorySample& s : plan.samples) t.points.push_back(toMsg(s));
  res->closure = toMsg(plan.closure);
  res->grasp_start = toFlatStateMsg(plan.grasp_start);
  res->grasp_end = toFlatStateMsg(plan.grasp_end);
}

bool loadVehicleParams(const ros::NodeHandle& nh, VehicleParams* vehicle, std::string* why) {
  VehicleParams p;
  const std::string ns = nh.getNamespace() == "/" ? "/vehicle/" : nh.getNamespace() + "/vehicle/";
  const struct {
    const char* name;
    double* value;
  } scalars[] = {{"mass", &p.mass},
                 {"arm_length", &p.arm_length},
                 {"drag_to_thrust", &p.drag_to_thrust},
                 {"min_rotor_force", &p.min_rotor_force},
                 {"max_rotor_force", &p.max_rotor_force},
                 {"gripper_azimuth", &p.gripper_azimuth},
                 {"gripper_zenith", &p.gripper_zenith},
                 {"gripper_radius", &p.gripper_radius},
                 {"min_grasp_duration", &p.min_grasp_duration},
                 {"gravity", &p.gravity}};
  for (const auto& s : scalars) {
    if (!nh.getParam("vehicle/" + std::string(s.name), *s.value)) {
      *why = "missing or non-numeric parameter " + ns + s.name + " (load quad_bringup/config/vehicle.yaml)";
      return false;
    }
  }
  std::vector<double> inertia;
  if (!nh.getParam("vehicle/inertia", inertia) || inertia.size() != 9) {
    *why = "missing parameter " + ns + "inertia (a list of 9 numbers, row-major, kg m^2)";
    return false;
  }
  for (int i = 0; i < 9; ++i) p.inertia(i / 3, i % 3) = inertia[i];
  const std::string invalid = p.validate();
  if (!invalid.empty()) {
    *why = "invalid vehicle parameters under " + ns + ": " + invalid;
    return false;
  }
  *vehicle = p;
  return true;
}

}  // namespace quad_grasp_planner
