// One body per node of the suite, run either as a process of its own (runAsNode, the executables) or as
// a nodelet (thread_nodelet.h: several in one process, where messages between them are handed over in
// memory, not through sockets). The body sees only a NodeContext: its node handles, its name, the queue
// its callbacks go to and whether it must stop.
#pragma once

#include <ros/callback_queue.h>
#include <ros/ros.h>

#include <functional>
#include <mutex>
#include <string>

namespace quad_grasp_planner {

struct NodeContext {
  ros::NodeHandle nh;    // the node's namespace (a node /quad/sim: /quad)
  ros::NodeHandle pnh;   // its private namespace (/quad/sim)
  std::string name;      // its fully qualified name, reported to lockstep and in logs
  ros::CallbackQueue* queue = nullptr;  // where every callback of nh and pnh goes
  std::function<bool()> ok;             // false once the node must stop (ROS shut down, nodelet unloaded)
  // Nodelets only: held while the body advertises and subscribes (released by setupDone or spin). roscpp
  // connects a publisher and a subscriber of one process twice when both are created at once in two
  // threads (advertise and subscribe each find the other and each add an in-memory link): every message
  // then arrives twice. One body at a time sets up.
  std::unique_lock<std::mutex> setup;

  // The body has created its publishers and subscribers (a body that spins a loop of its own calls it).
  void setupDone() {
    if (setup.owns_lock()) setup.unlock();
  }
  // setupDone(), then handles callbacks until ok() is false (the body's ros::spin()).
  void spin();
};

// A node body: sets up its subscriptions and spins (ctx.spin() or a loop of its own over ctx.queue);
// returns the process exit code.
using NodeBody = int (*)(NodeContext& ctx);

// The process's one mutex for NodeContext::setup (defined in the library: one per process, whichever
// shared library the nodelet came from).
std::mutex& nodeSetupMutex();

// ros::init under `name`, then body. own_clock: the node publishes /clock itself, so it must not also
// subscribe to it (its ros::Time stays wall time; it stamps with its own time).
int runAsNode(int argc, char** argv, const std::string& name, NodeBody body, bool own_clock = false);

}  // namespace quad_grasp_planner
