// mission: flies a scenario end to end (DESIGN.md section 3), a thin adapter of quad_bringup::Mission
// (mission.h: sequencing and measurement). Waits for the simulator, the planner and the controller; for
// each grasp calls /plan_grasp, places the target so that it reaches the meeting point at the planned
// grasp instant (the carrier agrees), sends the trajectory, waits for it to be flown, publishes the
// MissionResult and prints one summary line. Records the bag (every topic of the contract, the plans,
// RViz markers and flown paths; latched topics as latched). Exits 0 only when every grasp succeeded.
// Parameters: ~scenario_file, ~bag ("" = none), ~start_delay [s], ~settle_time [s], ~wait_timeout
// [wall s], ~payload_mass [kg] (unset: <~controller_ns>/believed_payload_mass, the base station's).
#include <quad_grasp_msgs/SetTarget.h>
#include <ros/ros.h>

#include <atomic>
#include <cstdio>

#include "quad_bringup/mission_ros.h"
#include "quad_bringup/ros_conversions.h"
#include "quad_grasp_planner/ros_conversions.h"

namespace qgp = quad_grasp_planner;
namespace qgm = quad_grasp_msgs;

int main(int argc, char** argv) {
  ros::init(argc, argv, "mission");
  ros::NodeHandle nh, pnh("~");
  quad_bringup::MissionNodeParams config;
  std::string why;
  std::vector<qgp::ScenarioGrasp> grasps;
  qgp::VehicleParams vehicle;
  if (!quad_bringup::loadMissionNodeParams(nh, pnh, &config, &why) ||
      !qgp::loadScenarioYaml(config.scenario_file, &grasps, &why) || !qgp::loadVehicleParams(nh, &vehicle, &why)) {
    ROS_FATAL("mission: %s", why.c_str());
    return 1;
  }
  const quad_bringup::MissionParams& params = config.mission;
  const double wait_timeout = config.wait_timeout;
  const std::string& bag_path = config.bag;
  quad_bringup::Mission mission(grasps, vehicle, params);
  ros::AsyncSpinner spinner(2);
  spinner.start();
  quad_bringup::BagRecorder bag(bag_path);
  std::atomic<bool> controller_ready{false};
  quad_bringup::recordMission(nh, &bag, &mission, &controller_ready);
  ros::Publisher traj_pub = nh.advertise<qgm::GraspTrajectory>("/quad/trajectory", 1, true);
  ros::Publisher result_pub = nh.advertise<qgm::MissionResult>("/mission/result", 10, true);
  quad_bringup::MissionViews views(nh, bag, vehicle);  // RViz: markers of vehicle, target and plans; flown paths
  ros::Timer flown_timer = nh.createTimer(ros::Duration(0.2), [&](const ros::TimerEvent&) { views.publishFlown(mission); });
  ros::ServiceClient planner = nh.serviceClient<qgm::PlanGrasp>("/plan_grasp");
  ros::ServiceClient set_target = nh.serviceClient<qgm::SetTarget>("/quad/sim/set_target");
  if (!quad_bringup::waitFor([] { return ros::Time::isValid() && !ros::Time::now().isZero(); }, wait_timeout, "/clock") ||
      !quad_bringup::waitFor([&] { return planner.exists() && set_target.exists(); }, wait_timeout, "/plan_grasp and /quad/sim/set_target") ||
      !quad_bringup::waitFor([&] { return mission.haveGroundTruth() && controller_ready; }, wait_timeout, "the simulator and controller")) {
    return 1;
  }
  ROS_INFO("mission: %zu grasp(s) from %s, payload %.3f kg%s%s", mission.grasps(), config.scenario_file.c_str(),
           params.payload_mass, bag_path.empty() ? "" : ", recording ", bag_path.c_str());
  views.publishMarkers();
  while (!mission.finished() && ros::ok()) {
    qgm::PlanGrasp srv;
    srv.request = quad_bringup::toMsg(mission.request());
    quad_bringup::FlownPlan plan;
    std::string problem = !planner.call(srv) ? "service call failed" : srv.response.success ? "" : srv.response.message;
    if (problem.empty()) problem = quad_bringup::fromMsg(srv.response, &plan);
    quad_bringup::GraspOutcome outcome;
    if (!problem.empty()) {
      outcome = mission.planningFailed(problem);
    } else {
      bag.writeLatched("/mission/plan", ros::Time::now(), srv.response);
      views.addPlan(srv.response, mission.index());
      mission.planned(ros::Time::now().toSec(), plan);
      qgm::GraspTrajectory traj = srv.response.trajectory;
      traj.header.stamp = ros::Time(mission.startTime());
      if (!mission.current().place) {
        qgm::SetTarget st;
        st.request.stamp = ros::Time(mission.startTime() + traj.grasp_time);
        st.request.position = srv.request.target_position;
        st.request.velocity = srv.request.target_velocity;
        if (!set_target.call(st) || !st.response.success) ROS_WARN("mission: could not place the target");
      }
      traj_pub.publish(traj);
      if (!quad_bringup::waitFor([&] { return ros::Time::now().toSec() >= mission.measureAt(); }, wait_timeout + traj.duration, "the maneuver")) {
        return 1;
      }
      outcome = mission.finish();
    }
    qgm::MissionResult result = quad_bringup::toMsg(outcome);
    result.header.stamp = ros::Time::now();
    result_pub.publish(result);
    bag.writeLatched("/mission/result", result.header.stamp, result);
    std::printf("%s\n", outcome.message.c_str());
    std::fflush(stdout);
  }
  flown_timer.stop();
  bag.close();
  if (!bag_path.empty()) std::printf("mission: bag written to %s\n", bag_path.c_str());
  std::printf("mission: %s\n", mission.allSucceeded() ? "all grasps succeeded" : "FAILED");
  std::fflush(stdout);
  ros::Duration(0.2).sleep();  // let the latched result reach late subscribers
  ros::shutdown();
  return mission.allSucceeded() ? 0 : 1;
}
