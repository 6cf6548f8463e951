#include "quad_bringup/in_process.h"

#include <quad_grasp_msgs/RotorCommand.h>

#include <algorithm>

#include "quad_grasp_planner/model_ros_conversions.h"
#include "quad_grasp_planner/ros_conversions.h"
#include "quad_sim_ode/ros_conversions.h"

namespace quad_bringup {

namespace qgp = quad_grasp_planner;
namespace qsc = quad_se3_controller;
namespace qs = quad_sim_ode;

bool loadInProcessConfig(const qgp::ParamSource& root, InProcessConfig* out, std::string* why) {
  InProcessConfig c = *out;
  const qgp::ParamSource quad = root.at("/quad"), sim = root.at("/quad/sim"), station = root.at("/quad/base_station"),
                         onboard = root.at("/quad/onboard_attitude"), tracker = root.at("/quad/target_tracker");
  const auto failed = [&](const std::string& who) {
    *why = who + ": " + *why;
    return false;
  };
  if (!qgp::loadVehicleParams(root, &c.vehicle, why)) return failed("vehicle");
  if (!qgp::loadPlannerOptions(root.at("/plan_grasp_server"), c.vehicle, &c.planner, why)) return failed("plan_grasp_server");
  if (!qs::loadSimWorldParams(quad, sim, &c.world, why) || !qs::loadSimRunnerParams(quad, sim, &c.runner, why)) {
    return failed("quad_sim");
  }
  double update_rate = 0.0;
  if (!qs::loadRadioLinkParams(root.at("/quad/radio_link"), &c.link, &c.link_seed, &update_rate, why)) {
    return failed("radio_link");
  }
  if (!qsc::loadGains(station, &c.station_gains, why) || !qsc::loadBaseStationParams(station, &c.station, why)) {
    return failed("base_station");
  }
  if (!qsc::loadGains(onboard, &c.onboard_gains, why) || !qsc::loadOnboardParams(onboard, &c.onboard, why)) {
    return failed("onboard_attitude");
  }
  if (!qsc::loadTargetEstimatorParams(tracker, &c.estimator, why)) return failed("target_tracker");
  if (!loadMissionNodeParams(root, root.at("/mission"), &c.mission, why)) return failed("mission");
  if (!qgp::loadScenarioYaml(c.mission.scenario_file, &c.grasps, why)) return failed("mission");
  *out = c;
  return true;
}

InProcessPipeline::InProcessPipeline(const InProcessConfig& config)
    : config_(config),
      sim_(config.world, config.runner),
      link_(config.link, config.link_seed),
      station_(config.vehicle, config.station_gains, config.station),
      onboard_(config.vehicle, config.onboard_gains, config.onboard),
      inbox_(&onboard_),
      estimator_(config.estimator),
      planner_(config.vehicle, config.planner),
      mission_(config.grasps, config.vehicle, config.mission.mission),
      replanner_(config.mission.replan) {}

InProcessPipeline::~InProcessPipeline() = default;

double InProcessPipeline::now() const { return sim_.world().time(); }

void InProcessPipeline::step() {
  const qs::SimTick tick = sim_.step();
  const double t = tick.time;
  ++counts_.physics_steps;
  qs::SimWorld& world = sim_.world();
  // What the step published, to its consumers, in the simulator's order of publishing.
  for (const qs::MocapSample& s : tick.sensors.mocap) {
    qsc::mocapReceived(&station_, instant_, qs::toPoseMsg(s, "world"));
  }
  for (const qs::MocapSample& s : tick.sensors.target_mocap) {
    const geometry_msgs::PoseStamped m = qs::toPoseMsg(s, "world");
    if (!estimator_.update(m.header.stamp.toSec(), qgp::toEigen(m.pose.position)).empty()) continue;
    const nav_msgs::Odometry e = qsc::toOdometryMsg(estimator_.estimate(), "world", "target_estimate");
    const TargetObservation seen = observationFromMsg(e);
    station_.targetEstimateReceived(seen.stamp, seen.position, seen.velocity);
    replanner_.estimateReceived(seen);
  }
  if (tick.odometry) {
    const qs::SimState& s = world.quad().state();
    const nav_msgs::Odometry body =
        qs::toOdometryMsg(t, s.position, s.attitude, s.velocity, s.omega_B, "world", "quad/base_link");
    const auto& o = body.pose.pose.orientation;
    mission_.groundTruth(body.header.stamp.toSec(), qgp::toEigen(body.pose.pose.position),
                         Eigen::Quaterniond(o.w, o.x, o.y, o.z));
    const nav_msgs::Odometry target = qs::toOdometryMsg(t, world.targetPosition(), Eigen::Quaterniond::Identity(),
                                                        world.targetVelocity(), Eigen::Vector3d::Zero(), "world", "target");
    mission_.targetTruth(target.header.stamp.toSec(), qgp::toEigen(target.pose.pose.position));
  }
  if (tick.gripper) {
    const bool holding = world.gripper().holding();
    station_.gripperStateReceived(holding);
    mission_.gripperState(holding);
  }
  // The base station at its instants (each one is the nodes' "now" until the next): control ticks on the
  // rate's grid, the gripper's instant.
  if (station_.controlTickDue(t)) {
    instant_ = t;
    if (const std::optional<qsc::BaseStationOutput> out = station_.update(t)) {
      reference_ = true;
      mission_.referenceShift(t, out->target_correction);
      quad_grasp_msgs::AttitudeCommand cmd = qsc::commandMsg(*out, t);
      link_.send(cmd.sent.isZero() ? t : cmd.sent.toSec(), cmd);
    }
  }
  if (station_.gripperActionDue(t)) {
    instant_ = t;
    if (const auto action = station_.takeGripperAction(t)) sim_.gripperCommand(*action == qsc::GripperAction::kClose);
  }
  // The radio link forwards what its channel starts sending, stamped with the arrival instant.
  while (const auto sent = link_.transmit(t)) {
    quad_grasp_msgs::AttitudeCommand m = sent->second;
    m.deliver_at = ros::Time(sent->first);
    const std::string warning = inbox_.received(m);
    if (!warning.empty()) warn("onboard_attitude: " + warning);
  }
  // The onboard loop answers each IMU sample; the simulator applies the answer before the next step.
  for (const qs::ImuSample& s : tick.sensors.imu) {
    const sensor_msgs::Imu imu = qs::toImuMsg(s, "quad/base_link", config_.world.imu);
    std::string warning;
    const qsc::OnboardOutput out = inbox_.imu(imu.header.stamp.toSec(), qgp::toEigen(imu.angular_velocity),
                                              qgp::toEigen(imu.linear_acceleration), &warning);
    if (!warning.empty()) warn("onboard_attitude: " + warning);
    if (out.mode == qsc::OnboardMode::kFailsafe && onboard_mode_ != out.mode) ++counts_.failsafe_entries;
    onboard_mode_ = out.mode;
    quad_grasp_msgs::RotorCommand cmd;
    cmd.header.stamp = imu.header.stamp;
    for (int i = 0; i < 4; ++i) cmd.forces[i] = out.forces(i);
    const Eigen::Vector4d forces(cmd.forces[0], cmd.forces[1], cmd.forces[2], cmd.forces[3]);
    sim_.rotorCommand(cmd.header.stamp.toSec(), forces);
    mission_.rotorCommand(cmd.header.stamp.toSec(), forces);
    ++counts_.rotor_commands;
  }
  counts_.sim_time = t;
  counts_.link_sent = link_.sent();
  counts_.link_dropped = link_.dropped();
}

bool InProcessPipeline::runTo(double t) {
  while (now() < t - 1e-9) {
    if (now() >= config_.duration_limit) return false;
    step();
  }
  instant_ = std::max(instant_, now());
  return true;
}

bool InProcessPipeline::waitUntil(double t, const char*) { return t <= now() + 1e-9 || runTo(t); }

bool InProcessPipeline::advance(double t) { return runTo(t); }

bool InProcessPipeline::waitFor(const std::function<bool()>& condition, const char* what) {
  const double give_up = now() + config_.mission.wait_timeout;
  while (!condition()) {
    if (now() >= give_up || !runTo(now() + 0.005)) {
      warn(std::string("mission: gave up waiting for ") + what);
      return false;
    }
  }
  return true;
}

std::string InProcessPipeline::plan(const qgp::PlanRequest& request, FlownPlan* flown) {
  // Through the service's messages, as the mission and the planner node convert them.
  quad_grasp_msgs::PlanGrasp::Response response;
  qgp::answerPlanGrasp(planner_, toMsg(request), &response);
  flown->answer = answers_.add(response);
  flown->planning_time = response.planning_time;
  counts_.planning_wall += response.planning_time;
  if (!response.success) return response.message;
  return fromMsg(response, flown);
}

void InProcessPipeline::placeTarget(double stamp, const Eigen::Vector3d& position, const Eigen::Vector3d& velocity) {
  bool ok = false;
  sim_.setTarget(ros::Time(stamp).toSec(), position, velocity, &ok);
  if (!ok) warn("mission: could not place the target");
}

void InProcessPipeline::send(const FlownPlan& plan, double start, bool, size_t) {
  const quad_grasp_msgs::PlanGrasp::Response* answer = answers_.find(plan.answer);
  if (!answer) {
    warn("mission: no answer numbered " + std::to_string(plan.answer) + " to send (the last two are kept)");
    return;
  }
  quad_grasp_msgs::GraspTrajectory traj = answer->trajectory;
  traj.header.stamp = ros::Time(start);
  const std::string problem = qsc::trajectoryReceived(&station_, instant_, traj);
  if (!problem.empty()) warn("base_station: refusing trajectory: " + problem);
}

void InProcessPipeline::warn(const std::string& message) { warnings_.push_back(message); }

std::vector<GraspOutcome> InProcessPipeline::run() {
  std::vector<GraspOutcome> outcomes;
  MissionFlight flight(*this, mission_, replanner_, {config_.mission.mission, config_.mission.replan.enabled});
  // As the mission node starts: ground truth and the controller's first reference before the first grasp.
  if (!waitFor([&] { return mission_.haveGroundTruth() && reference_; }, "the simulator and controller")) {
    outcomes.push_back(mission_.planningFailed("the simulator or the controller never started"));
    return outcomes;
  }
  while (!mission_.finished()) {
    GraspOutcome outcome;
    if (!flight.fly(&outcome)) {
      outcomes.push_back(mission_.planningFailed("given up at the sim-time limit of " +
                                                 std::to_string(config_.duration_limit) + " s"));
      break;
    }
    outcomes.push_back(outcome);
  }
  return outcomes;
}

}  // namespace quad_bringup
