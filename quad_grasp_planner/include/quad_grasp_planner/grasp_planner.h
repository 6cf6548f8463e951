// Minimum-time compound grasp planning (thesis Alg. 1, sections 6.4-6.7 and ch. 7):
// approach transfer (Alg. 2) -> gripper-closure trajectory -> departure transfer, minimising
// T_i + T_g + T_f over the closure parameters (zeta_g, xi_g, T_g[, xi_dot_g]) subject to the
// rotor-force limits along the whole compound trajectory, with NLopt.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <limits>
#include <nlopt.hpp>
#include <string>
#include <vector>

#include "quad_grasp_planner/closure.h"
#include "quad_grasp_planner/min_time_transfer.h"
#include "quad_grasp_planner/shape_optimisation.h"
#include "quad_grasp_planner/trajectory_sample.h"
#include "quad_grasp_planner/transfer.h"
#include "quad_grasp_planner/vehicle_params.h"

namespace quad_grasp_planner {

// kTransfer: no closure, one minimum-time transfer from `initial` to `final` for the vehicle holding
// depart_payload_mass (a leg of its own: a departure re-planned after the grasp, a move between two
// states). Its PlanResult has T_i = T_g = 0 and the transfer as its departure.
enum class PlanMode { kGlobal, kLocal, kFixed, kTransfer };
const char* toString(PlanMode mode);
// "" and "global" -> kGlobal, "local", "fixed", "transfer"; false otherwise.
bool parsePlanMode(const std::string& name, PlanMode* out);

// Which closure classes a request allows (the strings of the PlanGrasp contract are parsed once, at the
// ROS, CLI and scenario-file boundaries).
enum class ClassChoice { kAuto, kHorizontal, kVertical };
const char* toString(ClassChoice choice);
// "" and "auto" -> kAuto, "horizontal", "vertical"; false otherwise.
bool parseClassChoice(const std::string& name, ClassChoice* out);

// What a request's target state describes (PlanGrasp's `meeting`): kFixed, the target at the grasp
// instant t_g wherever that falls (the thesis' meaning: the meeting point is given); kFree, the target
// at the request's t = 0, moving at constant velocity, so that the planner also chooses t_g and with it
// the meeting point r_T(t_g) = r_T(0) + v_T t_g.
enum class Meeting { kFixed, kFree };
const char* toString(Meeting meeting);
// "" and "fixed" -> kFixed, "free"; false otherwise.
bool parseMeeting(const std::string& name, Meeting* out);

// Why a search stopped.
enum class StopReason { kDone, kConverged, kEvaluationLimit, kTimeBudget, kRoundoff, kOptimiserError };
const char* toString(StopReason reason);

struct PlannerOptions {
  double time_budget = 1.0;          // wall-clock budget per plan [s]; best feasible so far wins
  // A budget in compound evaluations per plan (0: none), which, unlike the wall clock, does not depend on
  // the machine: in lockstep the same request gives the same plan in every run. The global search's
  // tasks, which run in parallel (search_threads), are capped by it each: a class/direction's seeding
  // (with the guess' local run), each local run and the polish.
  int max_evaluations = 0;
  MinTimeTransferOptions transfer;   // Alg. 2 search
  double max_grasp_duration = 2.0;   // upper bound on T_g [s]
  double max_xi_rate = 6.0;          // |xi_dot_g| bound for vertical closures [rad/s]
  int local_max_evaluations = 300;   // per local optimisation
  double local_xtol = 1e-3;          // relative parameter tolerance of the local optimiser
  double local_ftol = 1e-3;          // absolute total-time tolerance of the local optimiser [s]
  int global_local_runs = 2;         // local optimisations from the best seeds, per class/direction
  bool warm_start_seeds = true;      // global: chain transfer warm starts through the seed grid
  nlopt::algorithm explore_algorithm = nlopt::LN_SBPLX;  // global: local runs from the seeds
  bool polish = true;                // global: one more Sbplx run from the best closure found
  // global: threads for the search's tasks (each class/direction's seeding, each local run; 0: as many as
  // the machine has cores; 1: one after the other). The plan is the same either way.
  int search_threads = 0;
  double verify_dt = 1e-3;           // independent dense check of the final plan [s]
  // A departure island (thesis section 6.6): when the departure comes out more than island_slack longer
  // than the request's depart_duration_guess (a re-plan: the flown one), or takes the vehicle below
  // min_height, it is reshaped with island_extra_points extra control points (0: never; not in the
  // thesis reference; with shape.extra_control_points > 0 every transfer is reshaped anyway).
  int island_extra_points = 4;
  double island_slack = 1.0;  // [s]
  // The floor is z = 0: a plan that takes the body origin or the gripper centre below this height, at
  // any sample, is refused [m]. -inf, the default, is the thesis' world without a floor (its 7.2 plans
  // take the gripper 9 cm below z = 0); the planner node sets 0.05 m. The searches know no floor at first
  // (it cuts the thesis space's free meetings into islands the meeting search misses); when the best plan
  // goes below it, the request is searched again with the floor in every transfer check
  // (floor_in_search, which also makes that the first search).
  double min_height = -std::numeric_limits<double>::infinity();
  bool floor_in_search = false;
  // Planned rotor forces stay this far inside the vehicle's limits [N], leaving the rest to the
  // controller. Where the request's own boundary states (or, in fixed mode, its closure) need forces
  // inside that band, the plan is made with half the margin they leave (PlanResult::rotor_force_margin):
  // what the vehicle can fly is refused only by the vehicle's limits.
  double rotor_force_margin = 0.0;
  // A tilt limit (body z from vertical) the whole plan keeps [rad], checked at verify_dt. The request is
  // planned without it first, and kept when it holds (nearly every plan: the limit is there for the rare
  // one that would tip over, and in every check it would reshape the searches' landscape); otherwise
  // searched again with the limit in every transfer check of the searches, the dense check's repair and
  // the closure (tilt_in_search, which also makes that the first search). kNoTiltLimit, the library's
  // default, keeps none (the shaped transfers keep shape.max_tilt anyway); the planner node sets 1.2 rad.
  // A request's max_tilt sets it for that request.
  double max_tilt = kNoTiltLimit;
  bool tilt_in_search = false;
  // The larger transfer search space (shape_optimisation.h): extra control points, placed after the
  // closure is chosen, and C^4 transfers (shape.continuity). extra_control_points = 0 with kC3 (the
  // defaults) is the thesis' transfer.
  ShapeOptions shape;
  // With C^4 transfers (shape.continuity kC4): the closure searches plan the thesis' C^3 transfers, which
  // the shaping then makes C^4 (true), instead of C^4 ones from the start (false). With extra points the
  // shaped transfers come out as short, and the search some 40 % faster (doc/optimality.md, "C^4
  // transfers, measured again"). No effect with C^3 transfers.
  bool search_c3_transfers = false;
  // With extra points: whether the approach is reshaped too (a fixed meeting's; a free meeting's never is,
  // its duration places the meeting). false: only the departure, after the grasp; the approach stays the
  // thesis' transfer, which arrives at the closure as gently as the thesis' plans.
  bool shape_approach = true;
  // Thesis-faithful configuration (benchmark reference): Nelder-Mead on T with 10 ms sampling and
  // SLSQP with finite-difference gradients, no warm starts.
  bool thesis_reference = false;
};

struct PlanRequest {
  FlatBoundary initial;
  FlatBoundary final;
  Eigen::Vector3d target_position = Eigen::Vector3d::Zero();  // at t_g (kFixed) or at t = 0 (kFree) [m]
  Eigen::Vector3d target_velocity = Eigen::Vector3d::Zero();  // [m/s]
  Meeting meeting = Meeting::kFixed;
  // Warm starts of the transfer searches (a re-plan: what is left of the flown plan's t_g, and its T_f):
  // the approach's (kFree: the meeting's, so that it finds the meeting nearest the one flown) and the
  // departure's. A transfer's feasible durations may be islands (thesis section 6.6) that a cold scan
  // misses and a warm start finds. <= 0: cold.
  double grasp_time_guess = 0.0;       // [s]
  double depart_duration_guess = 0.0;  // [s]
  // With extra control points (PlannerOptions::shape): the flown plan's departure (PlanResult::depart.freeShape()).
  // Of the same number of points and continuity, its shape, moved with the new closure's end, is where
  // the departure's shaping starts (a few SLSQP rounds instead of a shaping from the thesis' transfer);
  // kept when it passes and is shorter than the thesis' departure, else the departure is shaped as
  // without it. Empty: none.
  TransferShape depart_guess;
  // This request's wall-clock budget when below the planner's (PlannerOptions::time_budget): a re-plan
  // must answer before its splice instant; it bounds each transfer's shaping too (ShapeOptions::time_budget).
  // <= 0: the planner's.
  double time_budget = 0.0;  // [s]
  // This request's budget in compound evaluations when below the planner's (PlannerOptions::max_evaluations).
  // <= 0: the planner's.
  int max_evaluations = 0;
  // This request's extra transfer control points (PlannerOptions::shape): 0, the planner's setting; k > 0,
  // k of them; -1, none (the thesis' C^3 transfers, departure islands not reshaped either).
  int extra_control_points = 0;
  // This request's tilt limit along the whole plan [rad], at most pi; <= 0: the planner's (PlannerOptions::max_tilt).
  double max_tilt = 0.0;
  ClassChoice closure_class = ClassChoice::kAuto;
  PlanMode mode = PlanMode::kGlobal;
  ClosureParams guess;                 // local / fixed
  double min_grasp_duration = 0.0;     // <= 0: vehicle default [s]
  double sample_period = 0.0;          // <= 0: 0.01 s
  // Mass held at the gripper [kg] before and after the closure: a pick has 0 / m_p, a place m_p / 0.
  // Each phase is planned for the vehicle that flies it (VehicleParams::withPayload); the closure for
  // what both transfers hold (closurePayloadMass: a pick's target is held only once the gripper has
  // closed, a place's leaves as the gripper opens at t_g).
  double approach_payload_mass = 0.0;
  double depart_payload_mass = 0.0;
};


// What the gripper holds during the closure [kg]: what both transfers hold. A pick closes the gripper over
// the closure and holds its target from the end of it; a place opens it at t_g, and the target leaves
// as it opens (the simulator's gripper, the base station's payload model).
inline double closurePayloadMass(double approach_payload_mass, double depart_payload_mass) {
  return std::min(approach_payload_mass, depart_payload_mass);
}

struct PlanResult {
  bool success = false;
  std::string message;  // what was done, or why it failed
  ClosureParams closure;
  double approach_duration = 0.0;  // T_i [s] (= t_g)
  Eigen::Vector3d meeting_point = Eigen::Vector3d::Zero();  // the target at t_g [m]
  Meeting meeting = Meeting::kFixed;  // as requested
  double grasp_duration = 0.0;     // T_g [s]
  double depart_duration = 0.0;    // T_f [s]
  double totalDuration() const { return approach_duration + grasp_duration + depart_duration; }
  double graspTime() const { return approach_duration; }  // t_g [s]
  TransferTrajectory approach;
  ClosureTrajectory closure_trajectory;
  TransferTrajectory depart;
  FlatOutput grasp_start;  // flat outputs at t_g
  FlatOutput grasp_end;    // at t_g + T_g
  double planning_time = 0.0;  // wall [s]
  double search_time = 0.0;    // of which the optimisation, before the dense check and sampling [s]
  int evaluations = 0;         // compound objective evaluations
  // Anytime profile: each time the search found a better feasible compound plan, when (wall time
  // since the call) and its total duration T_i + T_g + T_f (before the dense check's repair) [s].
  struct Improvement {
    double time;
    double total;
  };
  std::vector<Improvement> progress;
  double max_violation = 0.0;  // worst rotor-limit violation of the plan, dense check [N], against the
                               // limits it was planned for (the vehicle's less rotor_force_margin)
  double rotor_force_margin = 0.0;  // the margin the plan keeps [N]: the option's, or less (see there)
  double max_tilt = 0.0;             // the plan's largest tilt (z_B from vertical) [rad]: the closure's at
                                     // 1 ms, the transfers' at the samples (a tilt limit is kept at 1 ms)
  bool below_floor = false;          // refused because the best plan went below min_height
  double sample_period = 0.01;
  double approach_payload_mass = 0.0;  // as requested [kg]: approach
  double depart_payload_mass = 0.0;    // [kg]: departure (the closure: closurePayloadMass)
  std::vector<TrajectorySample> samples;  // the trajectory at sample_period, last point at the end

  // The compound trajectory at any t in [0, totalDuration()]; `vehicle` is the empty vehicle, each
  // phase's state (thrust, torques, rotor forces) is that of the vehicle with the phase's payload.
  TrajectorySample evaluate(const VehicleParams& vehicle, double t) const;
};

class GraspPlanner {
 public:
  GraspPlanner(const VehicleParams& vehicle, const PlannerOptions& options = PlannerOptions());

  // Validates the request (a failure names the offending field) and plans. Deterministic.
  PlanResult plan(const PlanRequest& request) const;

  // The planning margin the request leaves [N]: options().rotor_force_margin, or, where its boundary
  // states (and, in fixed mode, its closure) need rotor forces within it, half of what they leave.
  double marginFor(const PlanRequest& request) const;
  // The tilt limit the whole plan keeps [rad]: options().max_tilt (kNoTiltLimit: none; the thesis
  // reference keeps none).
  double tiltLimit() const;

  // "" when the request is acceptable, else what is wrong with it.
  std::string validate(const PlanRequest& request) const;

  const VehicleParams& vehicle() const { return limits_; }
  const PlannerOptions& options() const { return options_; }

 private:
  using Clock = std::chrono::steady_clock;
  // The search of a validated request, with the planning margin settled.
  PlanResult search(const PlanRequest& request, Clock::time_point start) const;
  // A free meeting in global mode: seeded with a closure from fixed-meeting searches (see there).
  PlanResult planFreeGlobal(const PlanRequest& request, Clock::time_point start) const;
  // kTransfer: the transfer alone.
  PlanResult planTransfer(const PlanRequest& request, Clock::time_point start) const;

  // " (rotor limits of the plan: [..] N, the vehicle's [..] N less the .. N planning margin)", or "" without
  // a margin: what a failure's violations are measured against.
  std::string planningLimits() const;
  VehicleParams limits_;   // the vehicle as given: its rotor limits are the physical ones
  VehicleParams vehicle_;  // the vehicle the plans are made for: limits less the margin
  PlannerOptions options_;
};

}  // namespace quad_grasp_planner
