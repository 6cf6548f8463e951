// The mission as a nodelet (quad_bringup/Mission; nodelet_plugins.xml): the same body as the mission
// executable, on a thread of its own in the manager, so that what it records reaches it in memory.
#include <pluginlib/class_list_macros.hpp>

#include "quad_grasp_planner/nodes/thread_nodelet.h"

namespace quad_bringup {

int runMission(quad_grasp_planner::NodeContext& ctx);

class MissionNodelet : public quad_grasp_planner::ThreadNodelet<&runMission> {};

}  // namespace quad_bringup

PLUGINLIB_EXPORT_CLASS(quad_bringup::MissionNodelet, nodelet::Nodelet)
