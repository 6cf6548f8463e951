#include "sim_lockstep_link.h"

#include <quad_grasp_msgs/LockstepAck.h>
#include <rosgraph_msgs/Clock.h>

#include <string>

#include "quad_sim_ode/ros_conversions.h"
#include "quad_grasp_planner/nodes/publish_shared.h"

namespace quad_sim_ode {

SimLockstepLink::SimLockstepLink(ros::NodeHandle& nh, const SimRunnerParams& params, LockstepBarrier* barrier,
                                 ros::CallbackQueue* queue, std::function<bool()> ok)
    : params_(params), barrier_(barrier), queue_(queue), ok_(std::move(ok)) {
  // The instants go out on a topic of their own: /clock's connections are roscpp's own, without
  // TCP_NODELAY, and Nagle's algorithm holds such small messages for tens of milliseconds.
  instant_pub_ = nh.advertise<rosgraph_msgs::Clock>("/lockstep/clock", 10);
  ack_sub_ = nh.subscribe<quad_grasp_msgs::LockstepAck>(
      "/lockstep/ack", 2000, [this](const quad_grasp_msgs::LockstepAck::ConstPtr& m) { barrier_->report(fromMsg(*m)); },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
}

void SimLockstepLink::publishInstant(double t) {
  rosgraph_msgs::Clock c;
  c.clock = ros::Time(t);
  quad_grasp_planner::publishShared(instant_pub_, std::move(c));
}

void SimLockstepLink::waitForParticipants(const std::function<bool()>& partner_connected) {
  // Lockstep needs its partner: start stepping once it is connected, rather than spending a bounded
  // wait on every IMU sample before it is.
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(30.0);
  while (ok_() && !partner_connected() && ros::WallTime::now() < give_up) queue_->callAvailable(ros::WallDuration(0.01));
  if (!partner_connected()) ROS_WARN("quad_sim: lockstep: no rotor-command partner after 30 s; stepping anyway");
  // ... and once every node expected to hold it has reported (the mission, for one, holds t = 0 until
  // it is ready, so that it plans at the same sim instants in every run).
  const auto missing = [&] { return barrier_->missing(params_.lockstep_participants); };
  while (ok_() && !missing().empty() && ros::WallTime::now() < give_up) {
    publishInstant(0.0);  // every node answers an instant
    queue_->callAvailable(ros::WallDuration(0.01));
  }
  if (!missing().empty()) ROS_WARN("quad_sim: lockstep: no report from %s after 30 s; stepping without", missing().c_str());
}

void SimLockstepLink::holdStep(const SimTick& tick, SimRunner* sim, SimTopics* topics) {
  if (barrier_->instantReached(tick.time)) publishInstant(tick.time);
  sim->reportProductions(tick, barrier_);
  // The rotor command that answers this step's IMU sample must arrive before going on.
  if (sim->awaitsAnswer(tick)) {
    const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(params_.lockstep_timeout);
    while (!sim->answered(*tick.lockstep_wait_for) && ok_()) {
      if (ros::WallTime::now() > give_up) {
        sim->lockstepMissed();
        ROS_WARN("quad_sim: lockstep: no rotor command for the IMU sample at t = %.3f s within %.3f s wall: "
                 "stepping without until one comes", *tick.lockstep_wait_for, params_.lockstep_timeout);
        break;
      }
      queue_->callAvailable(ros::WallDuration(0.0002));
    }
  }
  // Every node that closes the loop has done what this instant asks of it.
  ros::WallTime since = ros::WallTime::now(), clock_again = since;
  for (std::string who; !(who = barrier_->blocking(tick.time, tick.time + sim->dt(), ros::WallTime::now().toSec())).empty() && ok_();) {
    queue_->callAvailable(ros::WallDuration(0.0002));
    const ros::WallTime wall = ros::WallTime::now();
    if (wall - clock_again > ros::WallDuration(0.02)) {
      publishInstant(tick.time);        // for a node that joined after this instant was published
      topics->publishClock(tick.time);  // and for one that waits for ROS time to move
      clock_again = wall;
    }
    if (wall - since > ros::WallDuration(1.0)) {
      ROS_WARN("quad_sim: lockstep: t = %.3f s, waiting for %s", tick.time, who.c_str());
      since = wall;
    }
  }
  for (const std::string& name : barrier_->newlyDead()) {
    ROS_WARN("quad_sim: lockstep: %s owed an answer for %.1f s wall: stepping without it until it reports again",
             name.c_str(), params_.lockstep_dead_after);
  }
}

}  // namespace quad_sim_ode
