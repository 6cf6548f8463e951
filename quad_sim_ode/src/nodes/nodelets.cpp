// The simulator's nodes as nodelets (quad_sim_ode/Sim, quad_sim_ode/RadioLink; nodelet_plugins.xml): the
// same bodies as the executables quad_sim and radio_link, each on a thread of its own in the manager.
#include <pluginlib/class_list_macros.hpp>

#include "quad_grasp_planner/nodes/thread_nodelet.h"

namespace quad_sim_ode {

int runSim(quad_grasp_planner::NodeContext& ctx);
int runRadioLink(quad_grasp_planner::NodeContext& ctx);

class SimNodelet : public quad_grasp_planner::ThreadNodelet<&runSim> {};
class RadioLinkNodelet : public quad_grasp_planner::ThreadNodelet<&runRadioLink> {};

}  // namespace quad_sim_ode

PLUGINLIB_EXPORT_CLASS(quad_sim_ode::SimNodelet, nodelet::Nodelet)
PLUGINLIB_EXPORT_CLASS(quad_sim_ode::RadioLinkNodelet, nodelet::Nodelet)
