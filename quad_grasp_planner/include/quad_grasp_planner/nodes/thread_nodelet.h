// A node body (node_context.h) as a nodelet: onInit starts the body on a thread of its own, with its own
// callback queue, so that it runs exactly as it does as a process (its callbacks in order, on one thread)
// while messages to and from the other nodelets of its manager stay in memory. Unloading stops it.
// Header-only: a package that uses it depends on nodelet and pluginlib (quad_sim_ode, quad_se3_controller,
// quad_bringup).
#pragma once

#include <nodelet/NodeletUnload.h>
#include <nodelet/nodelet.h>

#include <pthread.h>

#include <atomic>
#include <string>
#include <thread>

#include "quad_grasp_planner/nodes/node_context.h"

namespace quad_grasp_planner {

template <NodeBody Body>
class ThreadNodelet : public nodelet::Nodelet {
 public:
  ~ThreadNodelet() override {
    running_ = false;
    if (thread_.joinable()) thread_.join();
  }

 private:
  void onInit() override {
    context_.nh = getNodeHandle();
    context_.pnh = getPrivateNodeHandle();
    context_.nh.setCallbackQueue(&queue_);
    context_.pnh.setCallbackQueue(&queue_);
    context_.name = getName();
    context_.queue = &queue_;
    context_.ok = [this] { return running_ && ros::ok(); };
    thread_ = std::thread([this] {
      // Named after the nodelet (at most 15 characters: the kernel's limit), for top -H, perf and gdb.
      const std::string name = context_.name.substr(context_.name.find_last_of('/') + 1).substr(0, 15);
      pthread_setname_np(pthread_self(), name.c_str());
      context_.setup = std::unique_lock<std::mutex>(nodeSetupMutex());
      const int code = Body(context_);
      context_.setupDone();
      if (!running_) return;  // unloaded
      // A body that ends on its own (the mission done, an error, the simulator's ~duration) leaves as a
      // process would: it asks its manager to unload it, its loader then exits, and a launch that marked
      // that node required ends. (From another thread: unloading joins this one.)
      if (code != 0) NODELET_ERROR("%s stopped (exit code %d)", getName().c_str(), code);
      std::thread([name = getName()] {
        nodelet::NodeletUnload unload;
        unload.request.name = name;
        ros::service::call(ros::this_node::getName() + "/unload_nodelet", unload);
      }).detach();
    });
  }

  NodeContext context_;
  ros::CallbackQueue queue_;
  std::atomic<bool> running_{true};
  std::thread thread_;
};

}  // namespace quad_grasp_planner
