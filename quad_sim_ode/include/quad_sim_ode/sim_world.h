// The simulated lab in one ROS-free object: vehicle physics, motion capture, IMU, gripper and target.
// The simulator node and closed-loop tests drive it step by step.
#pragma once

#include <optional>
#include <vector>

#include "quad_sim_ode/quadrotor_sim.h"
#include "quad_sim_ode/sensors.h"
#include "quad_sim_ode/target_motion.h"

namespace quad_sim_ode {

struct SimWorldParams {
  SimParams vehicle;
  MocapParams mocap;
  ImuParams imu;
  GripperParams gripper;
  // The target's motion from t = 0 (SimRunnerParams::target replaces it when the runner starts).
  TargetMotionParams target;
  // Seeds every noise source: vehicle mocap seed, imu seed + 1, the target's random walk seed + 2 and
  // its motion capture seed + 3 (the radio link's is the link node's).
  unsigned seed = 0;
};

struct StepOutput {
  std::vector<MocapSample> mocap;         // samples released during this step
  std::vector<MocapSample> target_mocap;  // the target's, same model (its own seed)
  std::vector<ImuSample> imu;
  bool grasped = false;  // the grasp succeeded on this step
  std::optional<double> touchdown_speed;  // the vehicle touched the ground on this step, this fast [m/s]
};

class SimWorld {
 public:
  explicit SimWorld(const SimWorldParams& params);

  void resetHover(const Eigen::Vector3d& position, double yaw);
  void setRotorCommand(const Eigen::Vector4d& forces) { quad_.setRotorCommand(forces); }
  void closeGripper() { gripper_.close(quad_.time()); }
  void openGripper();
  // The target is at `position` at time `time` and moves at `velocity` from then on, whatever its
  // script said (ignored while held).
  void setTarget(double time, const Eigen::Vector3d& position, const Eigen::Vector3d& velocity);
  // The target moves on its own from now (its state at t = 0, its script, its random walk).
  void setTargetMotion(const TargetMotionParams& motion);

  StepOutput step(double dt);

  double time() const { return quad_.time(); }
  const QuadrotorSim& quad() const { return quad_; }
  const Gripper& gripper() const { return gripper_; }
  Eigen::Vector3d targetPosition() const;
  Eigen::Vector3d targetVelocity() const;

 private:
  SimWorldParams params_;
  QuadrotorSim quad_;
  MocapSensor mocap_;
  MocapSensor target_mocap_;
  ImuSensor imu_;
  // The accelerometer reads the mean specific force since its last sample (as a real one, low-passed
  // before it is sampled, does): it sees a touchdown's velocity step, which an instantaneous sample
  // between two physics steps would miss.
  Eigen::Vector3d velocity_change_ = Eigen::Vector3d::Zero();  // world [m/s]
  double since_sample_ = 0.0;                                  // [s]
  Gripper gripper_;
  TargetMotion target_;
};

}  // namespace quad_sim_ode
