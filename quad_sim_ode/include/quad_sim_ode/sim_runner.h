// The simulator node's stepping as a ROS-free application: one physics step at a time, what each step
// publishes (clock, sensors, ground truth, gripper state), the lockstep bookkeeping (the rotor command
// answering each IMU sample) and the pacing against the wall clock. The quad_sim node only converts and
// publishes; tests drive it through sim time without a master.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "quad_sim_ode/lockstep_barrier.h"
#include "quad_sim_ode/sim_world.h"

namespace quad_sim_ode {

struct SimRunnerParams {
  double physics_rate = 1000.0;      // [Hz], >= 100
  double real_time_factor = 1.0;     // sim s per wall s; 0 = as fast as possible
  bool lockstep = false;             // wait for the rotor command answering each IMU sample
  double lockstep_timeout = 0.05;    // longest such wait [wall s]
  // Lockstep of the whole pipeline (lockstep_barrier.h): the nodes waited for before the first step, and
  // how long a node may owe an answer before it is declared dead and stepped without [wall s].
  std::vector<std::string> lockstep_participants;
  double lockstep_dead_after = 5.0;
  double lockstep_slack = 0.0;       // sim time a node may take to handle a message, unless an instant comes first [s]
  double duration = 0.0;             // stop after this sim time [s]; 0 = run until shut down
  double odom_rate = 200.0;          // ground truth, target and tf [Hz]
  double gripper_state_rate = 50.0;  // gripper state, and on every change [Hz]
  double clock_rate = 0.0;           // /clock [Hz]; <= 0: every physics step
  Eigen::Vector3d initial_position = Eigen::Vector3d(0, 0, 1);  // hover start, world [m]
  double initial_yaw = 0.0;                                     // [rad]
  // The target from t = 0: state and optional motion script (a `meeting: free` scenario's `target`).
  TargetMotionParams target;

  // Empty when usable, else which parameter and what it must be.
  std::string validate() const;
};

// What one physics step asks the node to publish.
struct SimTick {
  double time = 0.0;        // sim time after the step [s]
  StepOutput sensors;       // mocap and IMU samples released, grasp success
  bool clock = false;       // publish /clock
  bool odometry = false;    // publish ground truth, target and tf
  bool gripper = false;     // publish the gripper state
  std::optional<double> lockstep_wait_for;  // lockstep: wait for a rotor command stamped at this IMU instant
  bool done = false;        // the duration is reached: stop
};

class SimRunner {
 public:
  SimRunner(const SimWorldParams& world, const SimRunnerParams& params);

  SimTick step();
  SimWorld& world() { return world_; }
  const SimWorld& world() const { return world_; }
  double dt() const { return 1.0 / params_.physics_rate; }

  // A rotor command stamped with the IMU instant it answers [s].
  void rotorCommand(double stamp, const Eigen::Vector4d& forces);
  // Where the target is at `time` [s] and its velocity (the carrier agrees). *ok is false, with the
  // reason returned, for non-finite values; otherwise it says what was done.
  std::string setTarget(double time, const Eigen::Vector3d& position, const Eigen::Vector3d& velocity, bool* ok);
  // A gripper command: close, or open.
  void gripperCommand(bool close);
  // Lockstep: has the command answering the IMU sample at `imu_stamp` arrived?
  bool answered(double imu_stamp) const { return last_rotor_stamp_ >= imu_stamp - 1e-9; }
  // Lockstep: must the node wait for the answer to this tick's IMU sample? Not after a missed answer
  // until a rotor command comes again (an onboard loop that died must not cost a timeout per sample).
  bool awaitsAnswer(const SimTick& tick) const { return tick.lockstep_wait_for && rotor_commands_ != commands_at_miss_; }
  void lockstepMissed() {
    ++lockstep_misses_;
    commands_at_miss_ = rotor_commands_;
  }
  // Lockstep: tells `barrier` what this tick published on the streams nodes consume (capture stamps of
  // the vehicle's and the target's poses, the gripper state's instant).
  void reportProductions(const SimTick& tick, LockstepBarrier* barrier) const;
  // Wall seconds since the start at which sim time t is due (pacing); nothing when as fast as possible.
  std::optional<double> wallDue(double t) const;

  long rotorCommands() const { return rotor_commands_; }
  long lockstepMisses() const { return lockstep_misses_; }

 private:
  SimRunnerParams params_;
  SimWorld world_;
  long k_ = 0;
  int odom_every_ = 1, gripper_every_ = 1, clock_every_ = 1;
  int last_gripper_state_ = -1;
  bool gripper_changed_ = true;
  double last_rotor_stamp_ = -1.0;
  long rotor_commands_ = 0, lockstep_misses_ = 0, commands_at_miss_ = -1;
};

}  // namespace quad_sim_ode
