// The controller's nodes as nodelets (quad_se3_controller/OnboardAttitude, BaseStation, TargetTracker;
// nodelet_plugins.xml): the same bodies as the executables, each on a thread of its own in the manager.
#include <pluginlib/class_list_macros.hpp>

#include "quad_grasp_planner/nodes/thread_nodelet.h"

namespace quad_se3_controller {

int runOnboardAttitude(quad_grasp_planner::NodeContext& ctx);
int runBaseStation(quad_grasp_planner::NodeContext& ctx);
int runTargetTracker(quad_grasp_planner::NodeContext& ctx);

class OnboardAttitudeNodelet : public quad_grasp_planner::ThreadNodelet<&runOnboardAttitude> {};
class BaseStationNodelet : public quad_grasp_planner::ThreadNodelet<&runBaseStation> {};
class TargetTrackerNodelet : public quad_grasp_planner::ThreadNodelet<&runTargetTracker> {};

}  // namespace quad_se3_controller

PLUGINLIB_EXPORT_CLASS(quad_se3_controller::OnboardAttitudeNodelet, nodelet::Nodelet)
PLUGINLIB_EXPORT_CLASS(quad_se3_controller::BaseStationNodelet, nodelet::Nodelet)
PLUGINLIB_EXPORT_CLASS(quad_se3_controller::TargetTrackerNodelet, nodelet::Nodelet)
