// mission (the node, or the nodelet quad_bringup/Mission): flies a scenario end to end (DESIGN.md section 3), a thin adapter of quad_bringup::Mission
// (mission.h: sequencing and measurement) and Replanner (replanner.h: re-planning in flight), through
// MissionFlight (mission_flight.h: the flight of each grasp) in a RosMissionWorld (mission_ros.h: the
// service calls, topics and lockstep). Waits for the simulator, the planner and the
// controller; for each grasp plans (a fixed meeting: places the target to meet the plan; a free one:
// plans from /target/estimate and re-plans while the approach is flown), sends the trajectory, waits for
// it to be flown, publishes the MissionResult and prints one summary line. Records the bag (every topic
// of the contract, the plans and re-plans, RViz markers and flown paths; latched topics as latched).
// Exits 0 only when every grasp succeeded. Parameters: README, "Parameters" (MissionNodeParams).
#include <ros/ros.h>

#include <atomic>
#include <cstdio>

#include "quad_bringup/mission_ros.h"
#include "quad_bringup/ros_conversions.h"
#include "quad_grasp_planner/nodes/node_context.h"
#include "quad_grasp_planner/ros_conversions.h"

namespace qgp = quad_grasp_planner;
namespace qgm = quad_grasp_msgs;

namespace quad_bringup {

int runMission(qgp::NodeContext& ctx) {
  ros::NodeHandle &nh = ctx.nh, &pnh = ctx.pnh;
  quad_bringup::MissionNodeParams config;
  std::string why;
  std::vector<qgp::ScenarioGrasp> grasps;
  qgp::VehicleParams vehicle;
  if (!quad_bringup::loadMissionNodeParams(nh, pnh, &config, &why) ||
      !qgp::loadScenarioYaml(config.scenario_file, &grasps, &why) || !qgp::loadVehicleParams(nh, &vehicle, &why)) {
    ROS_FATAL("mission: %s", why.c_str());
    return 1;
  }
  const double wait_timeout = config.wait_timeout;
  quad_bringup::Mission mission(grasps, vehicle, config.mission);
  // Lockstep: hold the simulator at its first step until this node is ready (the simulator waits for
  // its first report), so that the mission's instants are the same in every run. The simulator waits
  // while the mission plans, so a plan's and a re-plan's budgets are counted in evaluations: the same plans
  // every run, however busy the machine.
  qgp::LockstepClient lockstep(nh, ctx.name);
  if (!lockstep.enabled()) config.replan.replan_evaluations = config.mission.plan_evaluations = 0;
  quad_bringup::Replanner replanner(config.replan);
  lockstep.setNext(1e-3);
  lockstep.report();
  ros::AsyncSpinner spinner(2, ctx.queue);
  spinner.start();
  quad_bringup::BagRecorder bag(config.bag, ctx.name);
  std::atomic<bool> controller_ready{false};
  quad_bringup::recordMission(nh, &bag, &mission, &replanner, &controller_ready, &lockstep);
  ros::Publisher result_pub = nh.advertise<qgm::MissionResult>("/mission/result", 10, true);
  quad_bringup::MissionViews views(nh, bag, vehicle);  // RViz: markers of vehicle, target and plans; flown paths
  ros::Timer flown_timer = nh.createTimer(ros::Duration(0.2), [&](const ros::TimerEvent&) { views.publishFlown(mission); });
  quad_bringup::RosMissionWorld world(nh, bag, views, config, lockstep);
  quad_bringup::MissionFlight flight(world, mission, replanner, {config.mission, config.replan.enabled});
  ctx.setupDone();  // every publisher and subscription made: the next nodelet may set up (node_context.h)
  if (lockstep.enabled() && !config.bag.empty()) {
    // A recording that misses the first messages of a topic would make two runs' bags differ: the
    // simulator is held at its first step until every recorded topic is connected (or 10 s wall).
    quad_bringup::waitFor([&] { return bag.unconnected().empty(); }, 10.0, "every recorded topic's publisher");
    for (const std::string& topic : bag.unconnected()) ROS_WARN("mission: recording %s: no publisher yet", topic.c_str());
  }
  if (!quad_bringup::waitFor([] { return ros::Time::isValid() && !ros::Time::now().isZero(); }, wait_timeout, "/clock") ||
      !world.waitForServices(wait_timeout) ||
      !quad_bringup::waitFor([&] { return mission.haveGroundTruth() && controller_ready; }, wait_timeout,
                             "the simulator and controller", &lockstep)) {
    return 1;
  }
  ROS_INFO("mission: %zu grasp(s) from %s, payload %.3f kg, re-planning %s%s%s", mission.grasps(),
           config.scenario_file.c_str(), config.mission.payload_mass, config.replan.enabled ? "on" : "off",
           config.bag.empty() ? "" : ", recording ", config.bag.c_str());
  views.publishMarkers();
  while (!mission.finished() && ctx.ok()) {
    quad_bringup::GraspOutcome outcome;
    if (!flight.fly(&outcome)) return 1;
    qgm::MissionResult result = quad_bringup::toMsg(outcome);
    result.header.stamp = ros::Time::now();
    result_pub.publish(result);
    bag.writeLatched("/mission/result", result.header.stamp, result);
    std::printf("%s\n", outcome.message.c_str());
    std::fflush(stdout);
  }
  flown_timer.stop();
  lockstep.release();  // the simulator no longer waits for this node
  bag.close();
  if (!config.bag.empty()) std::printf("mission: bag written to %s\n", config.bag.c_str());
  std::printf("mission: %s\n", mission.allSucceeded() ? "all grasps succeeded" : "FAILED");
  std::fflush(stdout);
  ros::Duration(0.2).sleep();  // let the latched result reach late subscribers
  return mission.allSucceeded() ? 0 : 1;
}

}  // namespace quad_bringup
