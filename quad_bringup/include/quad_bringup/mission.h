// The mission as an application, ROS-free: everything the mission node decides and measures. It walks a
// scenario's grasps in order (a chained grasp starts where the previous one was planned to end; picks
// depart with the payload, places arrive with it), schedules each flown trajectory, collects ground
// truth and rotor commands as they arrive, and measures each grasp on it with the definitions of
// grasp_metrics.h. A metric without data is a failure with a reason, never a sentinel that passes.
// Time is sim time [s]; the node only calls the services, converts and publishes.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <mutex>
#include <string>
#include <vector>

#include "quad_bringup/grasp_metrics.h"
#include "quad_grasp_planner/scenario_io.h"
#include "quad_se3_controller/reference_trajectory.h"

namespace quad_bringup {

struct MissionParams {
  double start_delay = 0.5;   // the trajectory starts this long after its plan arrives [s]
  double plan_ahead = 1.0;    // a grasp with a start_time is planned this long before it [s]
  double first_plan_at = 0.5; // a grasp without one is planned at this sim time at the earliest [s] (in lockstep
                              // the mission is ready before: the plan, and so the flight, starts at the same instant in every run)
  double settle_time = 2.0;   // measured this long after the maneuver's end [s]
  double payload_mass = 0.0;  // what a pick departs with and a place arrives with [kg]
  int plan_evaluations = 10000;  // > 0: each grasp's first plan is budgeted in compound evaluations (the mission
                                 // uses it where sim time stands still while it plans: lockstep, in process;
                                 // a free global plan takes about 2 200 here), so that the machine's load
                                 // cannot change it; the server's wall budget stays as a backstop
  std::string validate() const;
};

// One flown (or failed) grasp, measured on ground truth: the fields of quad_grasp_msgs/MissionResult.
struct GraspOutcome {
  size_t grasp = 0, grasps = 0;  // 1-based index, and how many
  bool place = false, success = false, holding = false;
  double max_closure_error = 0.0;   // max |r_G - r_T| during the planned closure [m]
  double rms_tracking_error = 0.0;  // RMS |r_B - r_planned| over the maneuver [m]
  double final_hover_error = 0.0;   // |r_B - r_final| after settling [m]
  double saturated_time = 0.0;      // commanded rotor forces at a limit during the maneuver [s]
  double total_time = 0.0, planning_time = 0.0;  // [s]
  // Re-planning in flight (replanner.h): splices flown, re-plans dropped or refused, the rate achieved,
  // the planner's time per re-plan, and how far the meeting point moved from the first plan's.
  int replans = 0, replans_dropped = 0, replans_failed = 0;
  double replan_rate = 0.0, replan_time_median = 0.0, replan_time_max = 0.0, meeting_shift = 0.0;  // [Hz], [s], [m]
  std::string message;              // the one-line summary, or why it failed
};

// What the planner returned for the current grasp, as the mission flies it.
struct FlownPlan {
  quad_se3_controller::ReferenceTrajectory body;  // planned flat outputs from t = 0
  std::vector<TimedPoint> target;                 // planned target position, t from the plan's start [s]
  double grasp_time = 0.0, grasp_duration = 0.0, duration = 0.0;  // [s]
  double planning_time = 0.0;                                     // [s]
  std::string message;                                            // the planner's: what it did
  int answer = -1;                                                // the world's number for it (MissionWorld::plan)
  double sample_period = 0.01;                                    // of body's samples [s]
  std::string closure_class;
  quad_grasp_planner::ClosureParams closure;                      // the closure chosen
  quad_grasp_planner::TransferShape depart_shape;                 // its departure's, with extra points (a re-plan's guess)
};

struct ReplanStats;

class Mission {
 public:
  Mission(std::vector<quad_grasp_planner::ScenarioGrasp> grasps, const quad_grasp_planner::VehicleParams& vehicle,
          const MissionParams& params);

  size_t grasps() const { return grasps_.size(); }
  size_t index() const { return index_; }  // 0-based, of the current grasp
  bool finished() const { return index_ >= grasps_.size() || failed_; }
  bool allSucceeded() const { return all_ok_ && index_ >= grasps_.size(); }
  const quad_grasp_planner::ScenarioGrasp& current() const { return grasps_[index_]; }
  // The current grasp's planning request (a chained grasp starts where the previous plan ended).
  quad_grasp_planner::PlanRequest request() const;

  // Ground truth (body pose), commanded rotor forces and the gripper as they arrive (any thread).
  void groundTruth(double t, const Eigen::Vector3d& position, const Eigen::Quaterniond& attitude);
  void rotorCommand(double t, const Eigen::Vector4d& forces);
  void gripperState(bool holding);
  bool haveGroundTruth() const;
  // The flown paths of the body and of the gripper centre so far.
  void flownPaths(std::vector<TimedPoint>* body, std::vector<TimedPoint>* gripper) const;

  // The target's ground truth (any thread): closure errors are measured against it when it is there
  // (against the planned target path otherwise: the carrier agrees).
  void targetTruth(double t, const Eigen::Vector3d& position);
  // The base station's target feedback shifted the reference at time t by `shift` (any thread): the
  // tracking error is measured against the plan plus that shift, the reference the vehicle was given.
  void referenceShift(double t, const Eigen::Vector3d& shift);

  // The current grasp was planned at `now`: its trajectory starts start_delay later, or at `start` when
  // that is given (> 0: a maneuver start in sim time).
  void planned(double now, FlownPlan plan, double start = 0.0);
  // A re-plan flown from `splice` on: the reference from then on, and the grasp measured on its closure.
  void spliced(double splice, FlownPlan plan);
  double startTime() const { return t0_; }                                    // of the plan flown now [s]
  double measureAt() const { return t0_ + plan_.duration + params_.settle_time; }  // [s]
  // Measures the flown grasp on the ground truth collected so far and moves to the next one.
  GraspOutcome finish(const ReplanStats* replans = nullptr);
  // The current grasp could not be planned: the mission ends here.
  GraspOutcome planningFailed(const std::string& why);

 private:
  std::vector<quad_grasp_planner::ScenarioGrasp> grasps_;
  quad_grasp_planner::VehicleParams vehicle_;
  MissionParams params_;
  Eigen::Vector3d r_g_b_;
  size_t index_ = 0;
  bool failed_ = false, all_ok_ = true;
  FlownPlan plan_;
  double t0_ = 0.0;
  std::vector<std::pair<double, FlownPlan>> flown_;  // (start, plan) of the current grasp: its first plan and splices
  std::vector<TimedPoint> target_truth_;
  std::vector<TimedPoint> shifts_;  // the target feedback's (only the non-zero ones, and the first zero after)
  mutable std::mutex mutex_;
  std::vector<TimedPoint> body_;
  std::vector<Eigen::Quaterniond> attitude_;
  std::vector<std::pair<double, bool>> rotor_at_limit_;  // (stamp, a commanded force at F_min or F_max)
  bool holding_ = false;
};

}  // namespace quad_bringup
