#include "sim_topics.h"

#include <geometry_msgs/Vector3Stamped.h>
#include <nav_msgs/Odometry.h>
#include <quad_grasp_msgs/GripperState.h>
#include <rosgraph_msgs/Clock.h>

#include "quad_grasp_planner/nodes/publish_shared.h"
#include "quad_sim_ode/ros_conversions.h"

namespace quad_sim_ode {

namespace {

using quad_grasp_planner::publishShared;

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

SimFrames loadSimFrames(const ros::NodeHandle& pnh) {
  SimFrames f;
  pnh.param("world_frame", f.world, f.world);
  pnh.param("body_frame", f.body, f.body);
  pnh.param("gripper_frame", f.gripper, f.gripper);
  pnh.param("target_frame", f.target, f.target);
  return f;
}

SimTopics::SimTopics(ros::NodeHandle& nh, const SimFrames& frames, const SimWorldParams& params)
    : frames_(frames),
      imu_params_(params.imu),
      clock_(nh.advertise<rosgraph_msgs::Clock>("/clock", 10)),
      mocap_(nh.advertise<geometry_msgs::PoseStamped>("mocap/pose", 50)),
      imu_(nh.advertise<sensor_msgs::Imu>("imu", 50)),
      odom_(nh.advertise<nav_msgs::Odometry>("ground_truth/odom", 50)),
      target_(nh.advertise<nav_msgs::Odometry>("target/odom", 50)),
      target_mocap_(nh.advertise<geometry_msgs::PoseStamped>("target/mocap/pose", 50)),
      gripper_(nh.advertise<quad_grasp_msgs::GripperState>("gripper/state", 10, true)),
      touchdown_(nh.advertise<geometry_msgs::Vector3Stamped>("sim/touchdown", 10, true)),
      tf_(nh.advertise<tf2_msgs::TFMessage>("/tf", 100)) {
  static_tf_.sendTransform(
      transform(0.0, frames.body, frames.gripper, params.vehicle.gripper_offset, Eigen::Quaterniond::Identity()));
}

void SimTopics::publishClock(double t) {
  rosgraph_msgs::Clock clock;
  clock.clock = ros::Time(t);
  clock_.publish(clock);
}

void SimTopics::publish(const SimTick& tick, const SimWorld& world) {
  const double t = tick.time;
  if (tick.clock) publishClock(t);
  for (const MocapSample& s : tick.sensors.mocap) publishShared(mocap_, toPoseMsg(s, frames_.world));
  for (const MocapSample& s : tick.sensors.target_mocap) publishShared(target_mocap_, toPoseMsg(s, frames_.world));
  for (const ImuSample& s : tick.sensors.imu) publishShared(imu_, toImuMsg(s, frames_.body, imu_params_));
  if (tick.odometry) {
    const SimState& s = world.quad().state();
    publishShared(odom_, toOdometryMsg(t, s.position, s.attitude, s.velocity, s.omega_B, frames_.world, frames_.body));
    publishShared(target_, toOdometryMsg(t, world.targetPosition(), Eigen::Quaterniond::Identity(), world.targetVelocity(),
                                  Eigen::Vector3d::Zero(), frames_.world, frames_.target));
    for (const geometry_msgs::TransformStamped& tf :
         {transform(t, frames_.world, frames_.body, s.position, s.attitude),
          transform(t, frames_.world, frames_.target, world.targetPosition(), Eigen::Quaterniond::Identity())}) {
      tf2_msgs::TFMessage m;
      m.transforms.push_back(tf);
      publishShared(tf_, std::move(m));
    }
  }
  if (tick.sensors.touchdown_speed) {
    geometry_msgs::Vector3Stamped m;
    m.header.stamp = ros::Time(t);
    m.header.frame_id = frames_.world;
    m.vector.z = -*tick.sensors.touchdown_speed;
    touchdown_.publish(m);
  }
  if (tick.gripper) {
    quad_grasp_msgs::GripperState g;
    g.header.stamp = ros::Time(t);
    g.header.frame_id = frames_.gripper;
    g.state = static_cast<uint8_t>(world.gripper().state());
    g.holding = world.gripper().holding();
    g.position_error = world.gripper().positionError();
    g.velocity_error = world.gripper().velocityError();
    gripper_.publish(g);
  }
}

}  // namespace quad_sim_ode
