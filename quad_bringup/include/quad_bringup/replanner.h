// Re-planning in flight (what the thesis could not do on line, ch. 9), ROS-free: while the approach of a
// free-meeting pick is flown, it checks at `rate` whether the flown plan still meets the target as the
// latest estimate predicts it, and asks for a new plan when the predicted miss exceeds
// max(replan_tolerance, replan_sigmas x the prediction's standard deviation). (Re-planning without news
// only churns: from a mid-flight state the thesis' minimum transfer space gives another plan, t_g moved by
// tenths of a second, even for an unchanged target.) Each new
// plan starts from the flown plan's own flat state at a splice instant `splice_lead` ahead (on the flown
// plan's sample grid, so the state is a sample, not an interpolation), so the reference stays C^3. It
// is warm-started from the flown plan (its closure as the guess). Nothing is re-planned once the splice
// would fall within `commit_time` of t_g, nor during the closure. An answer that comes back after its
// splice instant, or does not start where the flown plan is, is dropped; a refused one is counted and
// the last good plan flown. Estimates are gated before they reach a request: non-finite, stale, or
// jumping farther than `max_estimate_jump` from the previous one's prediction. Time is sim time [s].
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "quad_bringup/mission.h"
#include "quad_grasp_planner/grasp_planner.h"

namespace quad_bringup {

struct ReplanParams {
  bool enabled = true;
  double rate = 10.0;              // re-plans per second [Hz]
  double commit_time = 0.6;        // no splice within this of t_g [s] (see the README: 0.3 s left the gripper
                                   // no time to settle on the last splice: 18-29 mm closure errors)
  double splice_lead = 0.3;        // the splice instant is this far ahead of the request [s]: under the test
                                   // command's load re-plans (fixed, then local) took up to 150 ms
  double replan_budget = 0.04;     // the planner's wall-clock budget per re-plan (< splice_lead) [s]
  int replan_evaluations = 150;    // > 0: a budget in compound evaluations per re-plan call instead (the mission
                                   // uses it in lockstep only, where the simulator waits while it plans: the
                                   // same re-plans in every run, whatever the machine's load)
  double max_estimate_age = 0.2;   // a plan is made only from an estimate this fresh [s]
  double max_estimate_jump = 0.5;  // an estimate this far from the previous one's prediction is rejected [m]
  double max_velocity_std = 0.05;  // nor is a plan made from an estimate whose velocity is this uncertain (a new
                                   // track: its first samples) [m/s, the axes' variances summed]
  double replan_tolerance = 0.005; // a predicted miss below this never triggers a re-plan [m]
  double replan_sigmas = 3.0;      // nor one within this many standard deviations of the prediction
  double max_grasp_shift = 3.0;    // a re-plan moving the grasp instant by more than this, or the maneuver's
                                   // end later by more, is dropped [s]: the free meeting has other solutions
                                   // (a grasp seconds later, metres away), a departure other islands (25 s)
  double reoptimise_shift = 1.0;   // a fixed-mode answer that moves them by more is asked again in local mode,
                                   // and the one that moves them less flown [s] (see Replanner::ask)
  double max_splice_position_jump = 0.001;  // the base station's limits, checked before a plan is sent [m]
  double max_splice_velocity_jump = 0.01;   // [m/s]
  // fixed: the flown closure kept (a few ms), local when the planner refuses that (its departure may be
  // an island that moved with the meeting) or its answer moves the flown plan by more than
  // reoptimise_shift (Replanner::ask); local: the closure always re-optimised from the flown one.
  quad_grasp_planner::PlanMode mode = quad_grasp_planner::PlanMode::kFixed;
  std::string validate() const;
};

struct TargetObservation {
  double stamp = 0.0;  // [s]
  Eigen::Vector3d position = Eigen::Vector3d::Zero(), velocity = Eigen::Vector3d::Zero();
  double position_variance = 0.0, velocity_variance = 0.0;  // summed over the axes [m^2], [m^2/s^2]
  Eigen::Vector3d at(double t) const { return position + velocity * (t - stamp); }
  // Standard deviation of at(t) [m] (position and velocity errors taken as uncorrelated: an upper bound
  // for a filter's positive correlation is not needed at the horizons re-planning looks at).
  double sigmaAt(double t) const { return std::sqrt(position_variance + (t - stamp) * (t - stamp) * velocity_variance); }
};

// What one grasp's re-planning did (GraspOutcome and MissionResult carry it).
struct ReplanStats {
  int checks = 0;  // times the flown plan was checked against the estimate and still met it
  int requests = 0, spliced = 0, dropped = 0, failed = 0;
  std::vector<double> planning_times;  // of every answered request, the planner's own [s]
  double first_request = 0.0, last_request = 0.0;  // [s]
  double meeting_shift = 0.0;      // |last meeting point - first| [m]
  double max_meeting_step = 0.0;   // largest move of the meeting point by one splice [m]
  // Checks and requests per second over the time re-planning ran (0 with fewer than two).
  double rate() const;
  double first_check = -1.0, last_check = -1.0;  // [s]
};

class Replanner {
 public:
  explicit Replanner(const ReplanParams& params) : params_(params) {}

  // The latest target estimate (any thread). "" when accepted; else why it was rejected.
  std::string estimateReceived(const TargetObservation& estimate);
  // The latest accepted estimate if it is fresh at `now` and its velocity known (max_velocity_std).
  std::optional<TargetObservation> estimate(double now) const;

  // A grasp's first plan, flown from `start`: re-plan it (`request` is the one that made it).
  void track(const quad_grasp_planner::PlanRequest& request, const FlownPlan& plan, double start);
  bool tracking() const { return tracking_; }
  void stop() { tracking_ = false; }

  // The next request when one is due at `now`, with *splice its splice instant; nothing otherwise (and,
  // when tracking stopped for good because the commit time is reached, tracking() turns false).
  std::optional<quad_grasp_planner::PlanRequest> due(double now, double* splice);
  // The instant the next check is due while tracking [s].
  double nextDue() const { return next_due_; }
  // The planner answered the request for `splice` at `now` with `plan` (its planning time in it). "" when
  // it is to be sent (the flown plan is then `plan` from `splice`); else why it is dropped.
  std::string answered(double now, double splice, const FlownPlan& plan);
  // How far `plan`, spliced at `splice`, moves the flown plan: the larger of its grasp instant's shift
  // (either way) and its maneuver's end's (later) [s]. answered() drops a plan beyond max_grasp_shift.
  double shift(double splice, const FlownPlan& plan) const;
  // The planner's answer to a request: "" with the plan, or why it refused.
  using PlanCall = std::function<std::string(const quad_grasp_planner::PlanRequest&, FlownPlan*)>;
  // Plans a due request as the mission does, through `call`. In fixed mode the flown closure is kept; when
  // that is refused, or its answer moves the flown plan by more than reoptimise_shift (after the target
  // turned the flown closure's departure can be an island seconds longer, or the free meeting jumps to
  // another solution a second later and metres away), the request is asked again in local mode (the
  // closure re-optimised from the flown one) and the answer that moves the flown plan less is kept. Its
  // planning time is both calls'. "" with *plan, or why the planner refused.
  std::string ask(quad_grasp_planner::PlanRequest request, double splice, const PlanCall& call, FlownPlan* plan) const;
  // The planner refused the request: the last good plan stays.
  void refused() { ++stats_.failed; }

  const ReplanStats& stats() const { return stats_; }
  const FlownPlan& flown() const { return plan_; }
  double flownStart() const { return start_; }

 private:
  // How much `plan`, spliced at `splice`, moves the flown plan's grasp instant and its maneuver's end [s].
  std::pair<double, double> moves(double splice, const FlownPlan& plan) const;

  ReplanParams params_;
  mutable std::mutex mutex_;
  std::optional<TargetObservation> estimate_;
  bool tracking_ = false;
  quad_grasp_planner::PlanRequest request_;
  FlownPlan plan_;
  double start_ = 0.0, next_due_ = 0.0;
  Eigen::Vector3d first_meeting_ = Eigen::Vector3d::Zero(), meeting_ = Eigen::Vector3d::Zero();
  ReplanStats stats_;
};

// The meeting point of a plan: its target at t_g.
Eigen::Vector3d meetingPoint(const FlownPlan& plan);

}  // namespace quad_bringup
