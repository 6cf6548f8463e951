// The simulator's outgoing topics (DESIGN.md section 3): what one SimTick asks to publish, converted
// and published. ROS side of quad_sim (library quad_sim_ode_ros); frames come from the node's parameters.
#pragma once

#include <ros/ros.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_msgs/TFMessage.h>

#include <string>

#include "quad_sim_ode/sim_runner.h"

namespace quad_sim_ode {

struct SimFrames {
  std::string world = "world", body = "quad/base_link", gripper = "quad/gripper", target = "target";
};

class SimTopics {
 public:
  // Advertises /clock, mocap/pose, imu, ground_truth/odom, target/odom, target/mocap/pose (the target
  // seen by the same motion capture, its own seed), gripper/state (latched),
  // sim/touchdown (geometry_msgs/Vector3Stamped, latched: z = the vertical velocity of the point that
  // touched the ground, at the instant it did [m/s]) and tf,
  // and sends the static body -> gripper transform.
  SimTopics(ros::NodeHandle& nh, const SimFrames& frames, const SimWorldParams& params);
  void publishClock(double t);
  void publish(const SimTick& tick, const SimWorld& world);
  uint32_t imuSubscribers() const { return imu_.getNumSubscribers(); }

 private:
  SimFrames frames_;
  ImuParams imu_params_;
  ros::Publisher clock_, mocap_, imu_, odom_, target_, target_mocap_, gripper_, touchdown_;
  ros::Publisher tf_;  // /tf, as tf2_ros::TransformBroadcaster would, but shared (publish_shared.h)
  tf2_ros::StaticTransformBroadcaster static_tf_;
};

// The frame names from the private namespace (~world_frame, ~body_frame, ~gripper_frame, ~target_frame).
SimFrames loadSimFrames(const ros::NodeHandle& pnh);

}  // namespace quad_sim_ode
