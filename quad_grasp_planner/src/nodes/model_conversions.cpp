// The planner's ROS conversions that need only the vehicle model and the flat map (library
// quad_grasp_planner_model_ros: no planner, no NLopt), for the controller's nodes.
#include <Eigen/Geometry>
#include <vector>

#include "quad_grasp_planner/model_ros_conversions.h"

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

bool loadVehicleParams(const ParamSource& nh, VehicleParams* vehicle, std::string* why) {
  VehicleParams p;
  const std::string found = vehicleNamespace(nh);
  if (found.empty()) {
    *why = "no vehicle parameters at " + nh.resolveName("vehicle") +
           " or above it (load quad_bringup/config/vehicle.yaml, e.g. at /vehicle)";
    return false;
  }
  const std::string ns = found + "/";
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
    if (!nh.getParam(ns + s.name, *s.value)) {
      *why = "missing or non-numeric parameter " + ns + s.name + " (load quad_bringup/config/vehicle.yaml)";
      return false;
    }
  }
  std::vector<double> inertia;
  if (!nh.getParam(ns + "inertia", inertia) || inertia.size() != 9) {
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
