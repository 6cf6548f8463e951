// SimRunner (the quad_sim node's stepping), driven through sim time without a master: what each step
// publishes, the lockstep bookkeeping, the stop, the pacing, and the physics it steps.
#include <gtest/gtest.h>

#include <cmath>

#include "quad_sim_ode/sim_runner.h"

namespace quad_sim_ode {
namespace {

struct Counts {
  int steps = 0, clock = 0, odometry = 0, gripper = 0, imu = 0, mocap = 0, waits = 0;
};

Counts run(SimRunner& sim, double seconds) {
  Counts c;
  const int n = static_cast<int>(std::lround(seconds / sim.dt()));
  for (int k = 0; k < n; ++k) {
    const SimTick t = sim.step();
    ++c.steps;
    c.clock += t.clock;
    c.odometry += t.odometry;
    c.gripper += t.gripper;
    c.imu += static_cast<int>(t.sensors.imu.size());
    c.mocap += static_cast<int>(t.sensors.mocap.size());
    c.waits += t.lockstep_wait_for.has_value();
  }
  return c;
}

TEST(SimRunner, PublishesAtTheConfiguredRatesOfSimTime) {
  SimRunnerParams p;  // 1 kHz physics, odometry 200 Hz, gripper state 50 Hz, clock every step
  SimRunner sim(SimWorldParams(), p);
  const Counts c = run(sim, 1.0);
  EXPECT_EQ(c.steps, 1000);
  EXPECT_EQ(c.clock, 1000);
  EXPECT_EQ(c.odometry, 200);
  EXPECT_EQ(c.gripper, 51) << "50 Hz and once at start";
  EXPECT_NEAR(c.imu, 500, 1) << "the IMU's 500 Hz";
  EXPECT_NEAR(c.mocap, 200, 1) << "the motion capture's 200 Hz";
  EXPECT_EQ(c.waits, 0) << "no lockstep";
  p.clock_rate = 100.0;
  SimRunner slow_clock(SimWorldParams(), p);
  EXPECT_EQ(run(slow_clock, 1.0).clock, 100);
}

TEST(SimRunner, LockstepWaitsForTheCommandAnsweringEachImuSample) {
  SimRunnerParams p;
  p.lockstep = true;
  SimRunner sim(SimWorldParams(), p);
  int waits = 0;
  for (int k = 0; k < 100; ++k) {
    const SimTick t = sim.step();
    if (!t.lockstep_wait_for) continue;
    ++waits;
    ASSERT_FALSE(t.sensors.imu.empty());
    EXPECT_DOUBLE_EQ(*t.lockstep_wait_for, t.sensors.imu.back().stamp);
    EXPECT_FALSE(sim.answered(*t.lockstep_wait_for));
    sim.rotorCommand(*t.lockstep_wait_for - 0.002, Eigen::Vector4d::Constant(1.8));
    EXPECT_FALSE(sim.answered(*t.lockstep_wait_for)) << "an answer to the previous sample";
    sim.rotorCommand(*t.lockstep_wait_for, Eigen::Vector4d::Constant(1.8));
    EXPECT_TRUE(sim.answered(*t.lockstep_wait_for));
  }
  EXPECT_NEAR(waits, 50, 1) << "one wait per IMU sample (500 Hz) over 100 ms";
  EXPECT_EQ(sim.rotorCommands(), 2 * waits);
  sim.lockstepMissed();
  EXPECT_EQ(sim.lockstepMisses(), 1);
}

TEST(SimRunner, AfterAMissedAnswerItDoesNotWaitUntilARotorCommandComesAgain) {
  SimRunnerParams p;
  p.lockstep = true;
  SimRunner sim(SimWorldParams(), p);
  SimTick t;
  while (!(t = sim.step()).lockstep_wait_for) {
  }
  EXPECT_TRUE(sim.awaitsAnswer(t));
  sim.lockstepMissed();  // the onboard loop did not answer: it may have died
  while (!(t = sim.step()).lockstep_wait_for) {
  }
  EXPECT_FALSE(sim.awaitsAnswer(t)) << "no timeout per sample while it is silent";
  sim.rotorCommand(*t.lockstep_wait_for, Eigen::Vector4d::Constant(1.8));  // it answers again
  while (!(t = sim.step()).lockstep_wait_for) {
  }
  EXPECT_TRUE(sim.awaitsAnswer(t));
  EXPECT_FALSE(sim.awaitsAnswer(SimTick())) << "a tick without an IMU sample is not waited on";
}

TEST(SimRunner, ReportsWhatEachTickPublishedOnTheConsumedStreams) {
  SimRunnerParams p;
  p.lockstep = true;
  SimRunner sim(SimWorldParams(), p);
  LockstepBarrier barrier(5.0, 0.0);
  LockstepReport tracker;
  tracker.node = "target_tracker";
  tracker.consumed["target/mocap"] = -1e300;
  barrier.report(tracker);
  double stamp = -1.0;
  for (int k = 0; k < 50 && stamp < 0.0; ++k) {
    const SimTick t = sim.step();
    barrier.setTime(t.time);
    sim.reportProductions(t, &barrier);
    if (!t.sensors.target_mocap.empty()) stamp = t.sensors.target_mocap.back().stamp;
  }
  ASSERT_GE(stamp, 0.0) << "a target pose within 50 ms";
  EXPECT_NE(barrier.blocking(0.05, 0.051, 0.0).find("target_tracker (target/mocap)"), std::string::npos);
  tracker.consumed["target/mocap"] = stamp;
  barrier.report(tracker);
  EXPECT_EQ(barrier.blocking(0.05, 0.051, 0.0), "");
}

TEST(SimRunner, StopsAtTheDurationAndPacesAgainstTheWallClock) {
  SimRunnerParams p;
  p.duration = 0.25;
  p.real_time_factor = 2.0;
  SimRunner sim(SimWorldParams(), p);
  int steps = 0;
  SimTick t;
  do {
    t = sim.step();
    ++steps;
  } while (!t.done && steps < 10000);
  EXPECT_EQ(steps, 250);
  EXPECT_NEAR(t.time, 0.25, 1e-9);
  ASSERT_TRUE(sim.wallDue(1.0));
  EXPECT_DOUBLE_EQ(*sim.wallDue(1.0), 0.5) << "twice as fast as the wall clock";
  p.real_time_factor = 0.0;
  EXPECT_FALSE(SimRunner(SimWorldParams(), p).wallDue(1.0)) << "as fast as possible";
}

TEST(SimRunner, HoverForcesHoldTheInitialStateAndGravityActsWithout) {
  SimRunnerParams p;
  p.initial_position = Eigen::Vector3d(1, 2, 3);
  p.initial_yaw = 0.5;
  SimWorldParams w;
  SimRunner sim(w, p);
  const double hover = w.vehicle.mass * w.vehicle.gravity / 4.0;
  sim.rotorCommand(0.0, Eigen::Vector4d::Constant(hover));
  run(sim, 1.0);
  EXPECT_LT((sim.world().quad().state().position - p.initial_position).norm(), 1e-6);
  sim.rotorCommand(1.0, Eigen::Vector4d::Zero());
  run(sim, 0.3);
  // Free fall, after the 20 ms rotor lag has let the thrust go: about g t^2 / 2 (with drag and lag, a little less).
  const double drop = p.initial_position.z() - sim.world().quad().state().position.z();
  EXPECT_GT(drop, 0.5 * w.vehicle.gravity * 0.25 * 0.25);
  EXPECT_LT(drop, 0.5 * w.vehicle.gravity * 0.3 * 0.3);
}

TEST(SimRunner, GripperCommandsAndTargetsAreTakenAndPublished) {
  SimRunner sim{SimWorldParams(), SimRunnerParams()};
  sim.step();
  EXPECT_FALSE(sim.step().gripper);
  sim.gripperCommand(true);
  EXPECT_TRUE(sim.step().gripper) << "a command is published on the next step";
  bool ok = true;
  EXPECT_NE(sim.setTarget(1.0, Eigen::Vector3d(NAN, 0, 0), Eigen::Vector3d::Zero(), &ok), "set");
  EXPECT_FALSE(ok);
  EXPECT_EQ(sim.setTarget(1.0, Eigen::Vector3d(0, 0, 0.5), Eigen::Vector3d(0, 1, 0), &ok), "set");
  EXPECT_TRUE(ok);
  EXPECT_TRUE(sim.world().targetVelocity().isApprox(Eigen::Vector3d(0, 1, 0)));
}

TEST(SimRunnerParams, ValidateNamesTheBadParameter) {
  EXPECT_EQ(SimRunnerParams().validate(), "");
  SimRunnerParams p;
  p.physics_rate = 50.0;
  EXPECT_NE(p.validate().find("physics_rate"), std::string::npos);
  p = SimRunnerParams();
  p.real_time_factor = -1.0;
  EXPECT_NE(p.validate().find("real_time_factor"), std::string::npos);
  p = SimRunnerParams();
  p.initial_position.x() = NAN;
  EXPECT_NE(p.validate().find("initial"), std::string::npos);
}

}  // namespace
}  // namespace quad_sim_ode
