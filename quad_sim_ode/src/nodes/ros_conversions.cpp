#include "quad_sim_ode/ros_conversions.h"

#include <XmlRpcException.h>
#include <ros/ros.h>

#include <cmath>
#include <vector>

#include "quad_grasp_planner/model_ros_conversions.h"

namespace quad_sim_ode {
namespace {

void fill(geometry_msgs::Quaternion* m, const Eigen::Quaterniond& q) {
  m->w = q.w();
  m->x = q.x();
  m->y = q.y();
  m->z = q.z();
}

}  // namespace

geometry_msgs::PoseStamped toPoseMsg(const MocapSample& s, const std::string& frame_id) {
  geometry_msgs::PoseStamped m;
  m.header.stamp = ros::Time(s.stamp);
  m.header.frame_id = frame_id;
  m.pose.position.x = s.position.x();
  m.pose.position.y = s.position.y();
  m.pose.position.z = s.position.z();
  fill(&m.pose.orientation, s.attitude);
  return m;
}

sensor_msgs::Imu toImuMsg(const ImuSample& s, const std::string& frame_id, const ImuParams& p) {
  sensor_msgs::Imu m;
  m.header.stamp = ros::Time(s.stamp);
  m.header.frame_id = frame_id;
  m.orientation_covariance[0] = -1.0;  // no orientation estimate
  m.angular_velocity.x = s.angular_velocity.x();
  m.angular_velocity.y = s.angular_velocity.y();
  m.angular_velocity.z = s.angular_velocity.z();
  m.linear_acceleration.x = s.linear_acceleration.x();
  m.linear_acceleration.y = s.linear_acceleration.y();
  m.linear_acceleration.z = s.linear_acceleration.z();
  for (int i = 0; i < 3; ++i) {
    m.angular_velocity_covariance[4 * i] = p.gyro_noise * p.gyro_noise;
    m.linear_acceleration_covariance[4 * i] = p.accel_noise * p.accel_noise;
  }
  return m;
}

nav_msgs::Odometry toOdometryMsg(double stamp, const Eigen::Vector3d& p, const Eigen::Quaterniond& q,
                                 const Eigen::Vector3d& v_W, const Eigen::Vector3d& w_B,
                                 const std::string& frame_id, const std::string& child_frame_id) {
  nav_msgs::Odometry m;
  m.header.stamp = ros::Time(stamp);
  m.header.frame_id = frame_id;
  m.child_frame_id = child_frame_id;
  m.pose.pose.position.x = p.x();
  m.pose.pose.position.y = p.y();
  m.pose.pose.position.z = p.z();
  fill(&m.pose.pose.orientation, q);
  // REP 105: twist in the child frame.
  const Eigen::Vector3d v_B = q.inverse() * v_W;
  m.twist.twist.linear.x = v_B.x();
  m.twist.twist.linear.y = v_B.y();
  m.twist.twist.linear.z = v_B.z();
  m.twist.twist.angular.x = w_B.x();
  m.twist.twist.angular.y = w_B.y();
  m.twist.twist.angular.z = w_B.z();
  return m;
}

SimParams simParamsFrom(const quad_grasp_planner::VehicleParams& vehicle) {
  SimParams v;
  v.mass = vehicle.mass;
  v.inertia = vehicle.inertia;
  v.arm_length = vehicle.arm_length;
  v.drag_to_thrust = vehicle.drag_to_thrust;
  v.min_rotor_force = vehicle.min_rotor_force;
  v.max_rotor_force = vehicle.max_rotor_force;
  v.gravity = vehicle.gravity;
  v.gripper_offset = vehicle.gripperOffsetBody();
  return v;
}

bool loadSimWorldParams(const quad_grasp_planner::ParamSource& nh, const quad_grasp_planner::ParamSource& pnh, SimWorldParams* out,
                        std::string* why) {
  // The vehicle: the same vehicle.yaml the planner and the controller read. What only the truth knows
  // (motor lag, drag, the target's mass) is the simulator's own, in sim.yaml.
  quad_grasp_planner::VehicleParams vehicle;
  if (!quad_grasp_planner::loadVehicleParams(nh, &vehicle, why)) return false;
  SimWorldParams p;
  p.vehicle = simParamsFrom(vehicle);
  SimParams& v = p.vehicle;
  p.gripper.closing_time = vehicle.min_grasp_duration;
  long seed = 0;
  if (!quad_grasp_planner::readNumbers(
          pnh,
          {{"motor_time_constant", &v.motor_time_constant},
           {"linear_drag", &v.linear_drag},
           {"ground_height", &v.ground_height},
           {"mocap/rate", &p.mocap.rate},
           {"mocap/latency", &p.mocap.latency},
           {"mocap/position_noise", &p.mocap.position_noise},
           {"mocap/attitude_noise", &p.mocap.attitude_noise},
           {"mocap/dropout_probability", &p.mocap.dropout_probability},
           {"imu/rate", &p.imu.rate},
           {"imu/latency", &p.imu.latency},
           {"imu/gyro_noise", &p.imu.gyro_noise},
           {"imu/gyro_bias_walk", &p.imu.gyro_bias_walk},
           {"imu/accel_noise", &p.imu.accel_noise},
           {"imu/accel_bias_walk", &p.imu.accel_bias_walk},
           {"gripper/closing_time", &p.gripper.closing_time},
           {"gripper/position_tolerance", &p.gripper.position_tolerance},
           {"gripper/velocity_tolerance", &p.gripper.velocity_tolerance},
           {"gripper/target_mass", &p.gripper.target_mass}},
          why) ||
      !quad_grasp_planner::readIntegers(pnh, {{"seed", &seed, 0, 4294967295L}}, why)) {
    return false;
  }
  p.seed = static_cast<unsigned>(seed);
  const std::string invalid = v.validate();
  if (!invalid.empty()) {
    *why = "invalid vehicle parameters: " + invalid;
    return false;
  }
  if (!(p.mocap.rate > 0.0) || !(p.imu.rate > 0.0) || p.mocap.latency < 0.0 || p.imu.latency < 0.0) {
    *why = "sensor rates must be > 0 and latencies >= 0";
    return false;
  }
  *out = p;
  return true;
}

std::vector<std::string> warnUnknownSimKeys(const quad_grasp_planner::ParamSource& pnh) {
  return quad_grasp_planner::warnUnknownKeys(
      pnh,
      {// SimWorldParams
       "motor_time_constant", "linear_drag", "ground_height", "mocap/rate", "mocap/latency", "mocap/position_noise",
       "mocap/attitude_noise", "mocap/dropout_probability", "imu/rate", "imu/latency", "imu/gyro_noise",
       "imu/gyro_bias_walk", "imu/accel_noise", "imu/accel_bias_walk", "gripper/closing_time",
       "gripper/position_tolerance", "gripper/velocity_tolerance", "gripper/target_mass", "seed",
       // SimRunnerParams
       "physics_rate", "real_time_factor", "lockstep_timeout", "lockstep_dead_after", "lockstep_slack", "lockstep_participants", "duration", "odom_rate", "gripper_state_rate",
       "clock_rate", "initial_yaw", "lockstep", "initial_position", "target/position", "target/velocity",
       "scenario_param", "scenario_wait",
       // frames
       "world_frame", "body_frame", "gripper_frame", "target_frame"},
      "quad_sim");
}

namespace {

double number(XmlRpc::XmlRpcValue& v) {
  if (v.getType() == XmlRpc::XmlRpcValue::TypeInt) return double(int(v));
  return double(v);  // throws XmlRpcException for anything but a number
}

Eigen::Vector3d vector3(XmlRpc::XmlRpcValue& v) {
  if (v.getType() != XmlRpc::XmlRpcValue::TypeArray || v.size() != 3) throw XmlRpc::XmlRpcException("not a list of 3 numbers");
  return Eigen::Vector3d(number(v[0]), number(v[1]), number(v[2]));
}

// A `meeting: free` target: where it is at t = 0 and what it does on its own (DESIGN.md section 3, the
// README's "Moving targets"). A `fixed` one (the thesis') is placed by the mission through ~set_target.
void scenarioTarget(XmlRpc::XmlRpcValue& target, TargetMotionParams* out) {
  TargetMotionParams m;
  m.position = vector3(target["position"]);
  if (target.hasMember("velocity")) m.velocity = vector3(target["velocity"]);
  if (target.hasMember("velocity_random_walk")) m.velocity_random_walk = number(target["velocity_random_walk"]);
  if (target.hasMember("motion")) {
    XmlRpc::XmlRpcValue& motion = target["motion"];
    if (motion.getType() != XmlRpc::XmlRpcValue::TypeArray) throw XmlRpc::XmlRpcException("motion must be a list");
    for (int i = 0; i < motion.size(); ++i) {
      XmlRpc::XmlRpcValue& e = motion[i];
      const std::string at = "motion[" + std::to_string(i) + "]: ";
      TargetMotionEntry entry;
      if (!e.hasMember("at")) throw XmlRpc::XmlRpcException(at + "needs 'at'");
      entry.at = number(e["at"]);
      if (e.hasMember("velocity") == e.hasMember("acceleration")) {
        throw XmlRpc::XmlRpcException(at + "needs exactly one of 'velocity' and 'acceleration'");
      }
      if (e.hasMember("velocity")) {
        entry.kind = TargetMotionEntry::Kind::kVelocity;
        entry.value = vector3(e["velocity"]);
        if (e.hasMember("ramp")) entry.ramp = number(e["ramp"]);
      } else {
        entry.kind = TargetMotionEntry::Kind::kAcceleration;
        entry.value = vector3(e["acceleration"]);
      }
      m.motion.push_back(entry);
    }
  }
  *out = m;
}

// The initial state of a scenario map (DESIGN.md section 3) at `param`: its first grasp's `initial`,
// and its target when that moves on its own (`meeting: free`).
bool scenarioInitialState(const quad_grasp_planner::ParamSource& nh, const std::string& param, double wait, SimRunnerParams* p,
                          std::string* why) {
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(wait);
  if (!nh.hasParam(param)) {
    ROS_INFO("quad_sim: waiting up to %.0f s for the scenario at %s (the mission's launch loads it)", wait, param.c_str());
  }
  while (ros::ok() && !nh.hasParam(param) && ros::WallTime::now() < give_up) ros::WallDuration(0.1).sleep();
  XmlRpc::XmlRpcValue scenario;
  if (!nh.getParam(param, scenario) || scenario.getType() != XmlRpc::XmlRpcValue::TypeStruct) {
    *why = "no scenario map at " + param;
    return false;
  }
  std::string part = "initial position/yaw";
  try {
    XmlRpc::XmlRpcValue entry = scenario.hasMember("grasps") ? scenario["grasps"][0] : scenario;
    p->initial_position = vector3(entry["initial"]["position"]);
    if (entry["initial"].hasMember("yaw")) p->initial_yaw = number(entry["initial"]["yaw"]);
    part = "target";
    if (entry.hasMember("target") && entry["target"].hasMember("meeting") &&
        std::string(entry["target"]["meeting"]) == "free") {
      scenarioTarget(entry["target"], &p->target);
    }
  } catch (const XmlRpc::XmlRpcException& e) {
    *why = "scenario at " + param + " has no usable " + part + ": " + e.getMessage();
    return false;
  }
  return true;
}

}  // namespace

bool loadSimRunnerParams(const quad_grasp_planner::ParamSource& nh, const quad_grasp_planner::ParamSource& pnh, SimRunnerParams* out,
                         std::string* why) {
  SimRunnerParams p = *out;
  double scenario_wait = 120.0;
  if (!quad_grasp_planner::readNumbers(pnh,
                                       {{"physics_rate", &p.physics_rate},
                                        {"real_time_factor", &p.real_time_factor},
                                        {"lockstep_timeout", &p.lockstep_timeout},
                                        {"lockstep_dead_after", &p.lockstep_dead_after},
                                        {"lockstep_slack", &p.lockstep_slack},
                                        {"duration", &p.duration},
                                        {"odom_rate", &p.odom_rate},
                                        {"gripper_state_rate", &p.gripper_state_rate},
                                        {"clock_rate", &p.clock_rate},
                                        {"initial_yaw", &p.initial_yaw},
                                        {"scenario_wait", &scenario_wait}},
                                       why)) {
    return false;
  }
  if ((pnh.hasParam("lockstep") && !pnh.getParam("lockstep", p.lockstep)) ||
      !quad_grasp_planner::readVector3(pnh, "initial_position", &p.initial_position, why) ||
      !quad_grasp_planner::readVector3(pnh, "target/position", &p.target.position, why) ||
      !quad_grasp_planner::readVector3(pnh, "target/velocity", &p.target.velocity, why)) {
    if (why->empty()) *why = pnh.resolveName("lockstep") + " must be a boolean";
    return false;
  }
  if (pnh.hasParam("lockstep_participants") && !pnh.getParam("lockstep_participants", p.lockstep_participants)) {
    *why = pnh.resolveName("lockstep_participants") + " must be a list of node names";
    return false;
  }
  std::string scenario_param;
  if (pnh.hasParam("scenario_param") && !pnh.getParam("scenario_param", scenario_param)) {
    *why = pnh.resolveName("scenario_param") + " must be a string (a parameter name)";
    return false;
  }
  if (!scenario_param.empty() &&
      !scenarioInitialState(nh, scenario_param, scenario_wait, &p, why)) {
    return false;
  }
  const std::string invalid = p.validate();
  if (!invalid.empty()) {
    *why = invalid;
    return false;
  }
  *out = p;
  return true;
}

LockstepReport fromMsg(const quad_grasp_msgs::LockstepAck& m) {
  LockstepReport r;
  r.node = m.node;
  r.stamp = m.stamp.toSec();
  r.next = m.next.toSec();
  for (size_t i = 0; i < m.consumes.size() && i < m.consumed.size(); ++i) r.consumed[m.consumes[i]] = m.consumed[i];
  for (size_t i = 0; i < m.produces.size() && i < m.produced.size(); ++i) r.produced[m.produces[i]] = m.produced[i];
  return r;
}

bool loadRadioLinkParams(const quad_grasp_planner::ParamSource& pnh, RadioLinkParams* out, unsigned* link_seed,
                         double* update_rate, std::string* why) {
  RadioLinkParams params = *out;
  double seed = 0.0, rate = 1000.0;
  quad_grasp_planner::warnUnknownKeys(pnh, {"latency", "jitter", "drop_probability", "max_rate", "seed", "update_rate"},
                                      "radio_link");
  if (!quad_grasp_planner::readNumbers(pnh,
                                       {{"latency", &params.latency},
                                        {"jitter", &params.jitter},
                                        {"drop_probability", &params.drop_probability},
                                        {"max_rate", &params.max_rate},
                                        {"seed", &seed},
                                        {"update_rate", &rate}},
                                       why)) {
    return false;
  }
  if (seed < 0 || params.latency < 0 || params.jitter < 0 || params.drop_probability < 0 || params.drop_probability > 1 ||
      params.max_rate < 0 || !(rate > 0)) {
    *why = "seed, latency, jitter, max_rate >= 0, drop_probability in [0, 1], update_rate > 0 (under " +
           pnh.getNamespace() + ")";
    return false;
  }
  *out = params;
  *link_seed = static_cast<unsigned>(seed) + 7;
  *update_rate = rate;
  return true;
}

}  // namespace quad_sim_ode
