// The mission node's ROS side, out of its main(): what it records (and feeds to the Mission), what it
// shows in RViz, and how it waits. ROS library quad_bringup_ros.
#pragma once

#include <quad_grasp_msgs/PlanGrasp.h>
#include <ros/ros.h>
#include <visualization_msgs/MarkerArray.h>

#include <atomic>
#include <functional>

#include "quad_bringup/bag_recorder.h"
#include "quad_grasp_planner/nodes/lockstep_client.h"
#include "quad_bringup/mission.h"
#include "quad_bringup/mission_flight.h"
#include "quad_bringup/replanner.h"
#include "quad_bringup/ros_conversions.h"

namespace quad_bringup {

// Records every topic of the contract (DESIGN.md section 3) in `bag`, feeding ground truth (vehicle and
// target), rotor commands and the gripper state to `mission` and the target estimate to `replanner`
// (a rejected one is logged with its reason); `controller_ready` turns true with the first reference.
// In lockstep each target estimate is reported handled to the simulator.
void recordMission(ros::NodeHandle& nh, BagRecorder* bag, Mission* mission, Replanner* replanner,
                   std::atomic<bool>* controller_ready, quad_grasp_planner::LockstepClient* lockstep);

// Polls `condition` until it holds, ROS shuts down or `wall_timeout` [s] passes (then logs `what`). In
// lockstep (`lockstep` given and enabled) the simulator is held between polls and let on 5 ms at a time.
bool waitFor(const std::function<bool()>& condition, double wall_timeout, const char* what,
             quad_grasp_planner::LockstepClient* lockstep = nullptr);

// What the mission shows in RViz (config/grasp.rviz), published latched and recorded as latched:
// /mission/markers (the vehicle and target models, and every plan so far, in one array) and the flown
// paths /mission/flown_path and /mission/flown_gripper_path.
class MissionViews {
 public:
  MissionViews(ros::NodeHandle& nh, BagRecorder& bag, const quad_grasp_planner::VehicleParams& vehicle);
  void publishMarkers();
  // Adds the plan of grasp `index` (0-based) to the markers and publishes them.
  void addPlan(const quad_grasp_msgs::PlanGrasp::Response& plan, size_t index);
  void publishFlown(const Mission& mission);

 private:
  BagRecorder& bag_;
  double gripper_radius_;
  visualization_msgs::MarkerArray markers_;
  ros::Publisher markers_pub_, flown_pub_, flown_gripper_pub_;
};

// The mission's world over ROS (MissionFlight flies each grasp through it): the /plan_grasp service,
// the carrier's /quad/sim/set_target, the trajectory on /quad/trajectory (the plan and each re-plan
// recorded in the bag as /mission/plan and /mission/replan, the plans drawn in RViz), and sim time: in
// lockstep (`lockstep` enabled) every decision is taken at a sim instant the simulator holds while the
// mission plans, so that a seed flies the same flight in every run.
class RosMissionWorld : public MissionWorld {
 public:
  RosMissionWorld(ros::NodeHandle& nh, BagRecorder& bag, MissionViews& views, const MissionNodeParams& config,
                  quad_grasp_planner::LockstepClient& lockstep);
  bool waitForServices(double timeout);

  double now() const override;
  bool waitUntil(double t, const char* what) override;
  bool advance(double t) override;
  bool waitFor(const std::function<bool()>& condition, const char* what) override;
  std::string plan(const quad_grasp_planner::PlanRequest& request, FlownPlan* plan) override;
  void placeTarget(double stamp, const Eigen::Vector3d& position, const Eigen::Vector3d& velocity) override;
  void send(const FlownPlan& plan, double start, bool splice, size_t grasp) override;
  void warn(const std::string& message) override;

 private:
  BagRecorder& bag_;
  MissionViews& views_;
  const MissionNodeParams& config_;
  ros::ServiceClient planner_, set_target_;
  ros::Publisher trajectory_;
  quad_grasp_planner::LockstepClient& lockstep_;
  RecentAnswers<quad_grasp_msgs::PlanGrasp::Response> answers_;
  long trajectories_ = 0;
};

}  // namespace quad_bringup
