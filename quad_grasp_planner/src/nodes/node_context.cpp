#include "quad_grasp_planner/nodes/node_context.h"

#include <vector>

namespace quad_grasp_planner {

std::mutex& nodeSetupMutex() {
  static std::mutex mutex;
  return mutex;
}

void NodeContext::spin() {
  setupDone();
  while (ok()) queue->callAvailable(ros::WallDuration(0.1));
}

int runAsNode(int argc, char** argv, const std::string& name, NodeBody body, bool own_clock) {
  // The clock source is not a sim-time client of itself: with /use_sim_time set, roscpp would subscribe
  // the node to the /clock it publishes and wake a thread for every tick. Remapping the parameter's name
  // for this node alone keeps it on wall time.
  std::string wall_time = "/use_sim_time:=/" + name + "_clock_source_runs_on_wall_time";
  std::vector<char*> args(argv, argv + argc);
  if (own_clock) args.push_back(wall_time.data());
  int count = static_cast<int>(args.size());
  ros::init(count, args.data(), name);
  NodeContext ctx;
  ctx.pnh = ros::NodeHandle("~");
  ctx.name = ros::this_node::getName();
  ctx.queue = ros::getGlobalCallbackQueue();
  ctx.ok = [] { return ros::ok(); };
  return body(ctx);
}

}  // namespace quad_grasp_planner
