// The target's own motion (a cart or conveyor nobody synchronises with the planner): a state at t = 0,
// then a script of entries in sim time (a new velocity reached over a ramp, or a constant acceleration
// until the next entry) and a seeded random walk on its horizontal velocity. ROS-free; the simulator
// advances it every physics step while the gripper does not hold it.
#pragma once

#include <Eigen/Core>
#include <random>
#include <string>
#include <vector>

namespace quad_sim_ode {

struct TargetMotionEntry {
  enum class Kind { kVelocity, kAcceleration };
  double at = 0.0;  // sim time the entry starts [s]
  Kind kind = Kind::kVelocity;
  Eigen::Vector3d value = Eigen::Vector3d::Zero();  // the new velocity [m/s], or the acceleration [m/s^2]
  double ramp = 0.0;  // kVelocity: the velocity changes linearly over this long [s]; 0 = a step
};

struct TargetMotionParams {
  Eigen::Vector3d position = Eigen::Vector3d(0, 0, 0.5);  // at t = 0, world [m]
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();     // at t = 0 [m/s]
  std::vector<TargetMotionEntry> motion;                  // in increasing `at`
  double velocity_random_walk = 0.0;  // on the horizontal velocity [m/s per sqrt(s)]; 0 = none
  // Empty when usable, else what is wrong (entries out of order, negative ramp, non-finite values).
  std::string validate() const;
};

class TargetMotion {
 public:
  TargetMotion(const TargetMotionParams& params, unsigned seed);

  // Integrates the motion from the current state's time to `t` (nothing when t is not later).
  void advance(double t);
  // Replaces the state: at `time` the target is at `position` moving at `velocity`, from then on at
  // constant velocity (what is left of the script is dropped; the random walk goes on). Used when the
  // target is placed by hand (~set_target) and when the gripper releases it.
  void set(double time, const Eigen::Vector3d& position, const Eigen::Vector3d& velocity);

  // Extrapolated from the current state at its velocity (exact between advance() calls at constant
  // velocity, and for a state set ahead of the simulation's time).
  Eigen::Vector3d position(double t) const { return position_ + velocity_ * (t - time_); }
  const Eigen::Vector3d& velocity() const { return velocity_; }
  const Eigen::Vector3d& acceleration() const { return acceleration_; }
  double time() const { return time_; }

 private:
  // The script entry `next_` starts at time_: apply it.
  void startEntry();

  TargetMotionParams params_;
  std::mt19937 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  double time_ = 0.0;
  Eigen::Vector3d position_, velocity_, acceleration_ = Eigen::Vector3d::Zero();
  size_t next_ = 0;               // next script entry
  double ramp_end_ = -1.0;        // a velocity ramp ends here [s] (< time_: none)
  Eigen::Vector3d ramp_velocity_ = Eigen::Vector3d::Zero();
};

}  // namespace quad_sim_ode
