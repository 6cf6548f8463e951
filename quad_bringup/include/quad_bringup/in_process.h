// The whole pipeline in one process, without a master: the simulator (SimRunner), the radio link
// (RadioLink), the base station (BaseStation), the onboard loop (OnboardController through its
// OnboardInbox), the target tracker (TargetEstimator), the planner (GraspPlanner, through the service's
// message conversions) and the mission (MissionFlight over this MissionWorld), stepped together in sim
// time as lockstep steps the nodes: every message a physics step produces is handled before the next
// step, each node runs at the instants it asks for, the mission plans while sim time stands still. The
// messages the nodes exchange are built and read by the nodes' own conversions, so every value (stamps
// rounded to ROS time, float64 fields) is the one a node would see. What the pipeline is given comes
// from the parameters a launch would set (`roslaunch --dump-params`, ParamSource), read by the nodes'
// own loaders: `rosrun quad_bringup campaign --in-process` flies campaigns this way at many times the
// speed of the ROS pipeline.
#pragma once

#include <quad_grasp_msgs/AttitudeCommand.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "quad_bringup/mission_flight.h"
#include "quad_bringup/ros_conversions.h"
#include "quad_grasp_planner/grasp_planner.h"
#include "quad_grasp_planner/model_ros_conversions.h"
#include "quad_se3_controller/base_station.h"
#include "quad_se3_controller/onboard_controller.h"
#include "quad_se3_controller/ros_conversions.h"
#include "quad_se3_controller/target_estimator.h"
#include "quad_sim_ode/sim_runner.h"

namespace quad_bringup {

// Every node's parameters, as the nodes read them from the same parameter names.
struct InProcessConfig {
  quad_grasp_planner::VehicleParams vehicle;
  quad_grasp_planner::PlannerOptions planner;
  quad_sim_ode::SimWorldParams world;
  quad_sim_ode::SimRunnerParams runner;
  quad_sim_ode::RadioLinkParams link;
  unsigned link_seed = 7;
  quad_se3_controller::ControllerGains station_gains, onboard_gains;
  quad_se3_controller::BaseStationParams station;
  quad_se3_controller::OnboardParams onboard;
  quad_se3_controller::TargetEstimatorParams estimator;
  MissionNodeParams mission;
  std::vector<quad_grasp_planner::ScenarioGrasp> grasps;
  double duration_limit = 600.0;  // sim time after which the flight is given up [s]
};

// Reads every node's parameters from `root` (the root namespace of a dump) under the names the launch
// files use (/vehicle, /plan_grasp_server, /quad/sim, /quad/radio_link, /quad/base_station,
// /quad/onboard_attitude, /quad/target_tracker, /mission) and the mission's scenario file. False, with why.
bool loadInProcessConfig(const quad_grasp_planner::ParamSource& root, InProcessConfig* config, std::string* why);

struct InProcessCounts {
  long physics_steps = 0, rotor_commands = 0, link_sent = 0, link_dropped = 0, failsafe_entries = 0;
  double sim_time = 0.0;       // [s]
  double planning_wall = 0.0;  // the planner's own time over every call [wall s]
};

class InProcessPipeline : public MissionWorld {
 public:
  explicit InProcessPipeline(const InProcessConfig& config);
  ~InProcessPipeline() override;

  // Flies every grasp of the scenario: the outcomes in order (a flight given up at duration_limit ends
  // with a failed outcome saying so).
  std::vector<GraspOutcome> run();
  const InProcessCounts& counts() const { return counts_; }
  // Warnings the flight logged (the nodes' ROS_WARNs), in order.
  const std::vector<std::string>& warnings() const { return warnings_; }

  double now() const override;
  bool waitUntil(double t, const char* what) override;
  bool advance(double t) override;
  bool waitFor(const std::function<bool()>& condition, const char* what) override;
  std::string plan(const quad_grasp_planner::PlanRequest& request, FlownPlan* plan) override;
  void placeTarget(double stamp, const Eigen::Vector3d& position, const Eigen::Vector3d& velocity) override;
  void send(const FlownPlan& plan, double start, bool splice, size_t grasp) override;
  void warn(const std::string& message) override;

 private:
  // One physics step, and what every node does with what it produced.
  void step();
  // Steps until sim time reaches t (the first step at or after it).
  bool runTo(double t);

  InProcessConfig config_;
  quad_sim_ode::SimRunner sim_;
  quad_sim_ode::RadioLink<quad_grasp_msgs::AttitudeCommand> link_;
  quad_se3_controller::BaseStation station_;
  quad_se3_controller::OnboardController onboard_;
  quad_se3_controller::OnboardInbox inbox_;
  quad_se3_controller::TargetEstimator estimator_;
  quad_grasp_planner::GraspPlanner planner_;
  Mission mission_;
  Replanner replanner_;
  RecentAnswers<quad_grasp_msgs::PlanGrasp::Response> answers_;
  double instant_ = 0.0;           // the latest instant a node ran at (a node's view of "now" in lockstep) [s]
  quad_se3_controller::OnboardMode onboard_mode_ = quad_se3_controller::OnboardMode::kWaiting;
  bool reference_ = false;         // the base station has produced a reference
  InProcessCounts counts_;
  std::vector<std::string> warnings_;
};

}  // namespace quad_bringup
