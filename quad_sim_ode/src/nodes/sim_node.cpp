// quad_sim: the physical truth of the lab (DESIGN.md section 3). Publishes /clock and every sensor and
// ground-truth topic, takes rotor and gripper commands, offers ~set_target. Parameters: vehicle/*
// (required), ~physics_rate [Hz], ~real_time_factor (1 = wall clock, 0 = as fast as possible),
// ~lockstep (wait for the rotor command answering each IMU sample), ~lockstep_timeout [wall s],
// ~clock_rate [Hz] (default: the physics rate), ~initial_position [m], ~initial_yaw [rad], ~target/position, ~target/velocity, ~duration [s, 0 =
// forever], ~seed, and the sensor/gripper parameters of ros_conversions.cpp.
#include <quad_grasp_msgs/GripperCommand.h>
#include <quad_grasp_msgs/GripperState.h>
#include <quad_grasp_msgs/RotorCommand.h>
#include <quad_grasp_msgs/SetTarget.h>
#include <XmlRpcException.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_broadcaster.h>

#include <vector>

#include "quad_sim_ode/ros_conversions.h"
#include "quad_sim_ode/sim_world.h"

namespace qs = quad_sim_ode;

namespace {

Eigen::Vector3d vectorParam(const ros::NodeHandle& pnh, const std::string& name, const Eigen::Vector3d& fallback) {
  std::vector<double> v;
  if (!pnh.getParam(name, v)) return fallback;
  if (v.size() != 3) {
    ROS_FATAL("quad_sim: ~%s must be a list of 3 numbers", name.c_str());
    ros::shutdown();
    return fallback;
  }
  return Eigen::Vector3d(v[0], v[1], v[2]);
}

geometry_msgs::TransformStamped transform(double stamp, const std::string& parent, const std::string& child,
                                          const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  geometry_msgs::TransformStamped t;
  t.header.stamp = ros::Time(stamp);
  t.header.frame_id = parent;
  t.child_frame_id = child;
  t.transform.translation.x = p.x();
  t.transform.translation.y = p.y();
  t.transform.translation.z = p.z();
  t.transform.rotation.w = q.w();
  t.transform.rotation.x = q.x();
  t.transform.rotation.y = q.y();
  t.transform.rotation.z = q.z();
  return t;
}

}  // namespace

int main(int argc, char** argv) {
  // The clock source is not a sim-time client of itself: with /use_sim_time set, roscpp would subscribe
  // this node to the /clock it publishes and wake a thread for every tick. Remapping the parameter's
  // name for this node alone keeps it on wall time (it stamps everything with the simulation's time).
  std::vector<char*> args(argv, argv + argc);
  std::string own_clock = "/use_sim_time:=/quad_sim_clock_source_runs_on_wall_time";
  args.push_back(own_clock.data());
  int args_count = static_cast<int>(args.size());
  ros::init(args_count, args.data(), "quad_sim");
  ros::NodeHandle nh, pnh("~");
  qs::SimWorldParams params;
  std::string why;
  if (!qs::loadSimWorldParams(nh, pnh, &params, &why)) {
    ROS_FATAL("quad_sim: %s", why.c_str());
    return 1;
  }
  double physics_rate = 1000.0, real_time_factor = 1.0, lockstep_timeout = 0.05, duration = 0.0, initial_yaw = 0.0;
  double odom_rate = 200.0, gripper_rate = 50.0;
  bool lockstep = false;
  std::string world_frame = "world", body_frame = "quad/base_link", gripper_frame = "quad/gripper",
              target_frame = "target";
  pnh.param("physics_rate", physics_rate, physics_rate);
  pnh.param("real_time_factor", real_time_factor, real_time_factor);
  pnh.param("lockstep", lockstep, lockstep);
  pnh.param("lockstep_timeout", lockstep_timeout, lockstep_timeout);
  pnh.param("duration", duration, duration);
  pnh.param("initial_yaw", initial_yaw, initial_yaw);
  pnh.param("odom_rate", odom_rate, odom_rate);
  pnh.param("gripper_state_rate", gripper_rate, gripper_rate);
  pnh.param("world_frame", world_frame, world_frame);
  pnh.param("body_frame", body_frame, body_frame);
  pnh.param("gripper_frame", gripper_frame, gripper_frame);
  pnh.param("target_frame", target_frame, target_frame);
  Eigen::Vector3d initial_position = vectorParam(pnh, "initial_position", Eigen::Vector3d(0, 0, 1));
  // A scenario loaded on the parameter server (DESIGN.md section 3) overrides the initial state.
  std::string scenario_param;
  pnh.param("scenario_param", scenario_param, scenario_param);
  if (!scenario_param.empty()) {
    // Split across hosts, the base-station host's launch loads the scenario: wait for it to arrive.
    double scenario_wait = 120.0;
    pnh.param("scenario_wait", scenario_wait, scenario_wait);
    const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(scenario_wait);
    if (!nh.hasParam(scenario_param)) {
      ROS_INFO("quad_sim: waiting up to %.0f s for the scenario at %s (the mission's launch loads it)", scenario_wait,
               scenario_param.c_str());
    }
    while (ros::ok() && !nh.hasParam(scenario_param) && ros::WallTime::now() < give_up) ros::WallDuration(0.1).sleep();
    XmlRpc::XmlRpcValue scenario;
    if (!nh.getParam(scenario_param, scenario) || scenario.getType() != XmlRpc::XmlRpcValue::TypeStruct) {
      ROS_FATAL("quad_sim: no scenario map at %s", scenario_param.c_str());
      return 1;
    }
    try {
      XmlRpc::XmlRpcValue entry = scenario.hasMember("grasps") ? scenario["grasps"][0] : scenario;
      XmlRpc::XmlRpcValue& p = entry["initial"]["position"];
      const auto number = [](XmlRpc::XmlRpcValue& v) {
        return v.getType() == XmlRpc::XmlRpcValue::TypeInt ? double(int(v)) : double(v);
      };
      initial_position = Eigen::Vector3d(number(p[0]), number(p[1]), number(p[2]));
      if (entry["initial"].hasMember("yaw")) initial_yaw = number(entry["initial"]["yaw"]);
    } catch (const XmlRpc::XmlRpcException& e) {
      ROS_FATAL("quad_sim: scenario at %s has no usable initial position/yaw: %s", scenario_param.c_str(),
                e.getMessage().c_str());
      return 1;
    }
  }
  if (!(physics_rate >= 100.0) || real_time_factor < 0.0 || !(odom_rate > 0.0) || !(gripper_rate > 0.0)) {
    ROS_FATAL("quad_sim: need ~physics_rate >= 100 Hz, ~real_time_factor >= 0 and positive publish rates");
    return 1;
  }

  qs::SimWorld world(params);
  world.resetHover(initial_position, initial_yaw);
  world.setTarget(0.0, vectorParam(pnh, "target/position", Eigen::Vector3d(0, 0, 0.5)),
                  vectorParam(pnh, "target/velocity", Eigen::Vector3d::Zero()));

  ros::Publisher clock_pub = nh.advertise<rosgraph_msgs::Clock>("/clock", 10);
  ros::Publisher mocap_pub = nh.advertise<geometry_msgs::PoseStamped>("mocap/pose", 50);
  ros::Publisher imu_pub = nh.advertise<sensor_msgs::Imu>("imu", 50);
  ros::Publisher odom_pub = nh.advertise<nav_msgs::Odometry>("ground_truth/odom", 50);
  ros::Publisher target_pub = nh.advertise<nav_msgs::Odometry>("target/odom", 50);
  ros::Publisher gripper_pub = nh.advertise<quad_grasp_msgs::GripperState>("gripper/state", 10, true);
  tf2_ros::TransformBroadcaster tf_broadcaster;
  tf2_ros::StaticTransformBroadcaster static_broadcaster;
  static_broadcaster.sendTransform(
      transform(0.0, body_frame, gripper_frame, params.vehicle.gripper_offset, Eigen::Quaterniond::Identity()));

  double last_rotor_stamp = -1.0;
  long rotor_commands = 0, lockstep_misses = 0;
  ros::Subscriber rotor_sub = nh.subscribe<quad_grasp_msgs::RotorCommand>(
      "rotor_cmd", 10,
      [&](const quad_grasp_msgs::RotorCommand::ConstPtr& msg) {
        world.setRotorCommand(Eigen::Vector4d(msg->forces[0], msg->forces[1], msg->forces[2], msg->forces[3]));
        last_rotor_stamp = msg->header.stamp.toSec();
        ++rotor_commands;
      },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  bool gripper_changed = true;
  ros::Subscriber gripper_sub = nh.subscribe<quad_grasp_msgs::GripperCommand>(
      "gripper/command", 10, [&](const quad_grasp_msgs::GripperCommand::ConstPtr& msg) {
        if (msg->command == quad_grasp_msgs::GripperCommand::CLOSE) {
          world.closeGripper();
          ROS_INFO("quad_sim: gripper closing at t = %.3f s (error to target %.4f m)", world.time(),
                   (world.quad().gripperPosition() - world.targetPosition()).norm());
        } else {
          world.openGripper();
          ROS_INFO("quad_sim: gripper open at t = %.3f s", world.time());
        }
        gripper_changed = true;
      });
  ros::ServiceServer target_srv = pnh.advertiseService<quad_grasp_msgs::SetTarget::Request,
                                                       quad_grasp_msgs::SetTarget::Response>(
      "set_target", [&](quad_grasp_msgs::SetTarget::Request& req, quad_grasp_msgs::SetTarget::Response& res) {
        const Eigen::Vector3d p(req.position.x, req.position.y, req.position.z);
        const Eigen::Vector3d v(req.velocity.x, req.velocity.y, req.velocity.z);
        if (!p.allFinite() || !v.allFinite()) {
          res.success = false;
          res.message = "position and velocity must be finite";
          return true;
        }
        world.setTarget(req.stamp.toSec(), p, v);
        res.success = true;
        res.message = world.gripper().holding() ? "set (ignored while held)" : "set";
        ROS_INFO("quad_sim: target at (%.3f, %.3f, %.3f) at t = %.3f s, velocity (%.3f, %.3f, %.3f)", p.x(),
                 p.y(), p.z(), req.stamp.toSec(), v.x(), v.y(), v.z());
        return true;
      });

  const double dt = 1.0 / physics_rate;
  const int odom_every = std::max(1, static_cast<int>(std::lround(physics_rate / odom_rate)));
  const int gripper_every = std::max(1, static_cast<int>(std::lround(physics_rate / gripper_rate)));
  double clock_rate = physics_rate;
  pnh.param("clock_rate", clock_rate, clock_rate);
  const int clock_every = std::max(1, static_cast<int>(std::lround(physics_rate / std::max(1.0, clock_rate))));
  ros::CallbackQueue* queue = ros::getGlobalCallbackQueue();
  ROS_INFO("quad_sim: hovering at (%.2f, %.2f, %.2f), %.0f Hz physics, real-time factor %.2f%s, seed %u",
           initial_position.x(), initial_position.y(), initial_position.z(), physics_rate, real_time_factor,
           lockstep ? ", lockstep" : "", params.seed);
  rosgraph_msgs::Clock clock;
  clock_pub.publish(clock);
  if (lockstep) {
    // Lockstep needs its partner: start stepping once a rotor-command publisher and an IMU subscriber
    // are connected, rather than spending a bounded wait on every IMU sample before they are.
    const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(30.0);
    while (ros::ok() && (rotor_sub.getNumPublishers() == 0 || imu_pub.getNumSubscribers() == 0) &&
           ros::WallTime::now() < give_up) {
      queue->callAvailable(ros::WallDuration(0.01));
    }
    if (rotor_sub.getNumPublishers() == 0) {
      ROS_WARN("quad_sim: lockstep: no rotor-command publisher after 30 s; stepping anyway");
    }
  }
  int last_state = -1;  // gripper state last published
  const ros::WallTime wall_start = ros::WallTime::now();
  for (long k = 1; ros::ok(); ++k) {
    queue->callAvailable();
    const qs::StepOutput out = world.step(dt);
    const double t = world.time();
    if (k % clock_every == 0) {
      clock.clock = ros::Time(t);
      clock_pub.publish(clock);
    }
    for (const qs::MocapSample& s : out.mocap) mocap_pub.publish(qs::toPoseMsg(s, world_frame));
    for (const qs::ImuSample& s : out.imu) imu_pub.publish(qs::toImuMsg(s, body_frame, params.imu));
    if (out.grasped) {
      ROS_INFO("quad_sim: grasp succeeded at t = %.3f s (max error while closing %.4f m)", t,
               world.gripper().maxPositionErrorWhileClosing());
      gripper_changed = true;
    }
    const qs::SimState& s = world.quad().state();
    if (k % odom_every == 0) {
      odom_pub.publish(qs::toOdometryMsg(t, s.position, s.attitude, s.velocity, s.omega_B, world_frame, body_frame));
      target_pub.publish(qs::toOdometryMsg(t, world.targetPosition(), Eigen::Quaterniond::Identity(),
                                           world.targetVelocity(), Eigen::Vector3d::Zero(), world_frame,
                                           target_frame));
      tf_broadcaster.sendTransform(transform(t, world_frame, body_frame, s.position, s.attitude));
      tf_broadcaster.sendTransform(
          transform(t, world_frame, target_frame, world.targetPosition(), Eigen::Quaterniond::Identity()));
    }
    if (gripper_changed || k % gripper_every == 0 || static_cast<int>(world.gripper().state()) != last_state) {
      quad_grasp_msgs::GripperState g;
      g.header.stamp = ros::Time(t);
      g.header.frame_id = gripper_frame;
      g.state = static_cast<uint8_t>(world.gripper().state());
      g.holding = world.gripper().holding();
      g.position_error = world.gripper().positionError();
      g.velocity_error = world.gripper().velocityError();
      gripper_pub.publish(g);
      gripper_changed = false;
      last_state = g.state;
    }
    // Lockstep: the rotor command that answers this step's IMU sample must arrive before going on.
    if (lockstep && !out.imu.empty()) {
      const double wanted = out.imu.back().stamp;
      const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(lockstep_timeout);
      while (last_rotor_stamp < wanted - 1e-9 && ros::ok()) {
        if (ros::WallTime::now() > give_up) {
          ++lockstep_misses;
          break;
        }
        queue->callAvailable(ros::WallDuration(0.0002));
      }
    }
    if (real_time_factor > 0.0) {
      const ros::WallTime due = wall_start + ros::WallDuration(t / real_time_factor);
      const ros::WallDuration ahead = due - ros::WallTime::now();
      if (ahead > ros::WallDuration(0)) ahead.sleep();
    }
    if (duration > 0.0 && t >= duration) break;
    if (k % static_cast<long>(10 * physics_rate) == 0) {
      const double wall = (ros::WallTime::now() - wall_start).toSec();
      ROS_INFO("quad_sim: t = %.1f s, real-time factor %.2f, %ld rotor commands, %ld lockstep misses", t,
               t / wall, rotor_commands, lockstep_misses);
    }
  }
  const double wall = (ros::WallTime::now() - wall_start).toSec();
  ROS_INFO("quad_sim: stopped at t = %.3f s after %.3f s wall (real-time factor %.2f), %ld lockstep misses",
           world.time(), wall, world.time() / std::max(wall, 1e-9), lockstep_misses);
  return 0;
}
