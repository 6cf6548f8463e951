// The simulator's side of lockstep over ROS (README, "Lockstep"): it takes the reports on /lockstep/ack
// into the LockstepBarrier (which decides whom a step waits for), publishes the instants the reporters
// asked for on /lockstep/clock, and waits, spinning the node's callbacks, until what the barrier and
// SimRunner say a step must wait for has come. Node-side transport only: the decisions are the ROS-free
// classes' (lockstep_barrier.h, sim_runner.h).
#pragma once

#include <ros/callback_queue.h>
#include <ros/ros.h>

#include <functional>

#include "quad_sim_ode/lockstep_barrier.h"
#include "quad_sim_ode/sim_runner.h"
#include "sim_topics.h"

namespace quad_sim_ode {

class SimLockstepLink {
 public:
  // queue: the node's callback queue (nh's); ok: false once the node must stop.
  SimLockstepLink(ros::NodeHandle& nh, const SimRunnerParams& params, LockstepBarrier* barrier,
                  ros::CallbackQueue* queue, std::function<bool()> ok);

  // Before the first step: until a rotor-command publisher and an IMU subscriber are connected
  // (`partner_connected`), then until every expected participant has reported, at most 30 s wall.
  void waitForParticipants(const std::function<bool()>& partner_connected);
  // After step `tick` was published: the rotor command answering its IMU sample (if one is awaited), then
  // every node that closes the loop done with this instant (or ROS shutting down).
  void holdStep(const SimTick& tick, SimRunner* sim, SimTopics* topics);
  void publishInstant(double t);

 private:
  const SimRunnerParams& params_;
  LockstepBarrier* barrier_;
  ros::CallbackQueue* queue_;
  std::function<bool()> ok_;
  ros::Publisher instant_pub_;
  ros::Subscriber ack_sub_;
};

}  // namespace quad_sim_ode
