// Publishing a message as a shared pointer. roscpp serialises a message published by reference for
// every subscriber, those in the same process included: a nodelet of the same manager then receives a
// deserialised copy, and each such publish writes to roscpp's poll-thread pipe to wake it. Published as
// a shared pointer to const, it goes to the subscribers of this process as that one object, with neither;
// subscribers in other processes get it serialised as before. The lockstep pipeline's nodelets exchange
// several thousand messages per simulated second (README, "Nodelets").
#pragma once

#include <ros/ros.h>

#include <boost/make_shared.hpp>
#include <type_traits>
#include <utility>

namespace quad_grasp_planner {

// The message is moved into the shared object (it is not to be changed once published).
template <class M>
void publishShared(const ros::Publisher& pub, M&& msg) {
  pub.publish(boost::make_shared<const std::decay_t<M>>(std::forward<M>(msg)));
}

}  // namespace quad_grasp_planner
