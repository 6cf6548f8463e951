// The base station as an application (thesis ch. 9), ROS-free: everything the base_station node decides.
// It holds hover where it first sees the vehicle until a trajectory is accepted, tracks it from its
// start instant, holds its final point afterwards, times the gripper (close at the start of the GRASP
// phase, or open when already holding: a place), softens the position loop around the closure, and
// stops commanding when motion capture goes stale so that the onboard failsafe takes over. Time is sim
// time [s] throughout; the node only converts messages and publishes.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <deque>
#include <limits>
#include <optional>
#include <string>

#include "quad_grasp_planner/trajectory_sample.h"
#include "quad_se3_controller/reference_trajectory.h"
#include "quad_se3_controller/se3_controller.h"

namespace quad_se3_controller {

struct BaseStationParams {
  double rate = 100.0;                 // control and command rate [Hz]
  double velocity_filter_alpha = 0.3;  // alpha-beta filter of the mocap position, (0, 1]
  double velocity_filter_beta = 0.03;  // (0, 2)
  double max_start_distance = 0.5;     // a trajectory starting farther from the vehicle is refused [m]
  double mocap_timeout = 0.1;          // no pose for this long: stop commanding [s]
  double reference_lead = 0.0;         // state and reference are predicted this far ahead (link delay) [s]
  double payload_mass = 0.0;           // modelled while the gripper reports holding [kg]
  double motor_time_constant = 0.0;    // the rotors' lag: a place's payload leaves the commands this early [s]
  double closure_gain_scale = 1.0;     // position-loop scale during the closure, [0, 1]
  double closure_soft_lead = 0.0;      // ramp to that scale over this time before t_g [s]; 0 = a step
  double snap_smoothing = 0.0;         // reference snap as central differences of jerk over +-h [s]
  double max_splice_position_jump = 0.001;  // a re-plan must start this close to the tracked reference [m]
  double max_splice_velocity_jump = 0.01;   // and its velocity this close [m/s]
  // Closing the loop on the target for the grasp: over this lead before t_g the reference is shifted by
  // the difference between where the target estimate predicts the target and where the plan put it, in
  // full during the closure and back to none over the same time after it [s]; 0: off (the plan alone).
  // Picks only (a place releases the target the gripper holds). A splice inside the lead carries the
  // shift over and takes it back by t_g.
  double target_feedback_lead = 0.0;
  double max_target_correction = 0.05;      // that shift, at most [m]
  double target_estimate_timeout = 0.2;     // an estimate older than this is not used (the shift is held) [s]

  // Empty when usable, else which parameter and what it must be.
  std::string validate() const;
};

// The position-loop scale at trajectory time t: 1 outside the closure, `scale` inside it, reached by a
// smoothstep over `soft_lead` before t_g (a step in the feedback would tilt the vehicle, and swing the
// gripper, just as the closure starts).
double closureGainScale(double t, double grasp_time, double grasp_duration, double soft_lead, double scale);

enum class GripperAction { kClose, kOpen };

// Where a plan put the target: at its grasp instant, moving at `velocity` (the plan translates the
// closure with the target's velocity, so this line is the plan's whole target path).
struct PlannedTarget {
  Eigen::Vector3d position_at_grasp = Eigen::Vector3d::Zero();  // [m]
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();           // [m/s]
};

// The weight of the target feedback at absolute time t for a grasp at tg lasting tgd with lead L: a
// quintic rise over [tg - L, tg], 1 during the closure, a quintic fall over [tgd end, + L]; with its
// first three time derivatives in d[0..2]. 0 (and zero derivatives) for L <= 0.
double targetFeedbackWeight(double t, double tg, double tgd, double lead, double d[3]);

struct BaseStationOutput {
  AttitudeCommand command;
  Eigen::Quaterniond measured_attitude = Eigen::Quaterniond::Identity();  // of the pose it is computed from
  double measurement_stamp = 0.0;  // capture instant of that pose [s]
  uint32_t sequence = 0;
  quad_grasp_planner::TrajectorySample reference;  // time = trajectory time (0 when holding)
  bool active = false;                             // a trajectory is being tracked
  TrackingErrors errors;
  Eigen::Vector3d target_correction = Eigen::Vector3d::Zero();  // the target feedback's shift, in reference [m]
};

class BaseStation {
 public:
  // Parameters must validate() (the node checks); the vehicle and gains are the controller's beliefs.
  BaseStation(const VehicleParams& vehicle, const ControllerGains& gains, const BaseStationParams& params);

  // A motion-capture pose captured at `stamp`, received at `now`. False (and ignored) when non-finite.
  bool mocapReceived(double now, double stamp, const Eigen::Vector3d& position, const Eigen::Quaterniond& attitude);
  // The held hover point, set by the first pose.
  const std::optional<quad_grasp_planner::FlatOutput>& hold() const { return hold_; }

  // The gripper reports holding or not, captured at `stamp` [s]; true when that changed (the payload model
  // follows it). A report captured at or before the station's last gripper action is ignored. A place does not
  // wait for it: opening the gripper releases the payload model at once (takeGripperAction), and the
  // commands that act mostly after the release instant already leave it out.
  bool gripperStateReceived(bool holding, double stamp = std::numeric_limits<double>::infinity());
  double payloadModel() const { return controller_.payloadMass(); }

  // A trajectory starting at `start` [s] (<= 0: now). "" when accepted; else why it was refused (the
  // current plan stays). One whose start falls within the trajectory being tracked is a splice (a
  // re-plan in flight): `start` must be ahead of now, and the new trajectory must start where the
  // reference will be then (within max_splice_position_jump and max_splice_velocity_jump): the tracked
  // one, or a splice still waiting for its instant (splices chain; a waiting one that starts later is
  // superseded). It takes over when the reference reaches `start`, so the command has no step, and the
  // gripper is re-armed for its grasp.
  // `target`: where the plan put the target (for the target feedback; none: the plan alone).
  std::string trajectoryReceived(double now, double start, const ReferenceTrajectory& trajectory, double grasp_time,
                                 double grasp_duration, const std::optional<PlannedTarget>& target = std::nullopt);
  // The latest target estimate (the target tracker's), captured at `stamp` [s]; false when non-finite.
  bool targetEstimateReceived(double stamp, const Eigen::Vector3d& position, const Eigen::Vector3d& velocity);
  // The shift the target feedback applied to the last reference [m].
  const Eigen::Vector3d& targetCorrection() const { return applied_correction_; }
  // The start of the trajectory tracked, or of an accepted splice still waiting for its instant [s].
  double trajectoryStart() const { return pending_.empty() ? trajectory_start_ : pending_.back().start; }
  bool splicePending() const { return !pending_.empty(); }
  long splices() const { return splices_; }
  // When the pending gripper action is due [s], if one is.
  std::optional<double> gripperActionTime() const;
  // The pending gripper action once `now` has reached its instant (it is then no longer pending).
  std::optional<GripperAction> takeGripperAction(double now);

  // True once `now` has reached the pending gripper action's instant (takeGripperAction then takes it).
  bool gripperActionDue(double now) const;

  // One control tick. Nothing before the first pose, nor while the last pose is older than
  // mocap_timeout (stale() then says so).
  std::optional<BaseStationOutput> update(double now);
  // Lockstep, where the simulator holds sim time for the station: whether a control tick is due at
  // `now` (the ticks lie on the rate's grid of sim time; one due counts as run), and the next instant
  // the station must run at (its next tick, or the gripper's instant if that comes first).
  bool controlTickDue(double now);
  double nextInstant() const;
  bool stale() const { return stale_; }
  // Whether the last update() is the one where motion capture went stale (worth one warning).
  bool wentStale() const { return went_stale_; }
  double mocapAge(double now) const { return now - last_mocap_arrival_; }

 private:
  VehicleParams vehicle_;
  BaseStationParams params_;
  BaseStationController controller_;
  VelocityEstimator estimator_;
  Eigen::Quaterniond attitude_ = Eigen::Quaterniond::Identity();
  double last_mocap_arrival_ = -1.0;
  std::optional<quad_grasp_planner::FlatOutput> hold_;
  struct Plan {
    ReferenceTrajectory trajectory;
    double start = 0.0, grasp_time = 0.0, grasp_duration = 0.0;
    std::optional<PlannedTarget> target;
  };
  // The target feedback's shift of the reference at absolute time t (added to ref's derivatives too).
  void correctForTarget(double t, quad_grasp_planner::FlatOutput* ref);
  // An accepted splice takes over once the reference instant (now + reference_lead) reaches its start.
  void promoteSplice(double now);
  void track(const Plan& plan);
  // The flat reference at absolute time t [s] with snap and yaw acceleration smoothed over +-snap_smoothing
  // (ReferenceTrajectory::atSmoothed), the differences reaching across a splice into the plan flown
  // before it or the one waiting to take over: the snap steps there (the new plan matches the old up to
  // jerk), and a step in the rotor forces, amplified by the motor-lag compensation, saturates them.
  quad_grasp_planner::FlatOutput referenceAt(double t, bool* active, int* phase) const;
  quad_grasp_planner::FlatOutput flatAt(double t) const;

  ReferenceTrajectory trajectory_;
  bool releases_ = false;  // the tracked plan is a place: its approach holds the payload up to t_g
  double trajectory_start_ = 0.0, grasp_time_ = 0.0, grasp_duration_ = 0.0;
  std::optional<PlannedTarget> planned_target_;
  bool feedback_on_ = false;  // the plan tracked is a pick with a target path
  struct {
    double stamp = -1.0;
    Eigen::Vector3d position = Eigen::Vector3d::Zero(), velocity = Eigen::Vector3d::Zero();
  } target_estimate_;
  Eigen::Vector3d correction_ = Eigen::Vector3d::Zero(), correction_rate_ = Eigen::Vector3d::Zero();  // held shift
  Eigen::Vector3d applied_correction_ = Eigen::Vector3d::Zero(), last_shift_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d residual_ = Eigen::Vector3d::Zero();  // the correction a splice carried over [m]
  double residual_weight_ = 0.0;                         // the new plan's feedback weight at the splice
  bool residual_pending_ = false, residual_active_ = false;
  std::deque<Plan> pending_;     // splices waiting for their instants, in order (each starts on the one before)
  std::optional<Plan> previous_;  // the plan the last splice replaced (for the smoothing across it)
  long splices_ = 0;
  bool grasp_pending_ = false, holding_ = false, stale_ = false, went_stale_ = false;
  uint32_t sequence_ = 0;
  // The thrust commanded for the instant it acts (now + reference_lead), with its rate: the last ones.
  struct SentThrust {
    double acting, thrust, rate;
  };
  static constexpr size_t kSentThrusts = 8;  // 80 ms of commands at 100 Hz: more than a pose's age
  std::deque<SentThrust> sent_thrust_;
  double thrustActingAt(double t) const;
  double last_update_ = -1.0;
  double last_action_ = -std::numeric_limits<double>::infinity();  // instant of the last gripper action [s]
  double next_tick_ = 0.0;  // lockstep: the next control tick's instant [s]
};

}  // namespace quad_se3_controller
