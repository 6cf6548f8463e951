// LockstepBarrier: who the simulator waits for, along a chain of nodes it does not know.
#include <gtest/gtest.h>

#include "quad_sim_ode/lockstep_barrier.h"

namespace qs = quad_sim_ode;

namespace {
qs::LockstepReport report(const std::string& node, double stamp, double next,
                          std::map<std::string, double> consumed = {}, std::map<std::string, double> produced = {}) {
  qs::LockstepReport r;
  r.node = node;
  r.stamp = stamp;
  r.next = next;
  r.consumed = std::move(consumed);
  r.produced = std::move(produced);
  return r;
}
}  // namespace

constexpr double kDt = 0.001;  // the physics step

TEST(LockstepBarrier, NobodyKnownNobodyWaitedFor) {
  qs::LockstepBarrier barrier;
  barrier.produced("quad/mocap", 0.005);
  EXPECT_EQ(barrier.blocking(1.0, 1.0 + kDt, 0.0), "");
}

TEST(LockstepBarrier, HoldsAtAReportersNextInstantUntilItReportsIt) {
  qs::LockstepBarrier barrier;
  barrier.report(report("base_station", 0.0, 0.010));
  EXPECT_EQ(barrier.blocking(0.009, 0.010, 0.0), "");  // the step to its instant is taken ...
  EXPECT_NE(barrier.blocking(0.010, 0.011, 0.0).find("base_station"), std::string::npos);  // ... not the next
  barrier.report(report("base_station", 0.010, 0.020));
  EXPECT_EQ(barrier.blocking(0.010, 0.011, 0.0), "");
  EXPECT_EQ(barrier.blocking(0.015, 0.016, 0.0), "");
  // A next instant between physics steps holds the first step at or after it.
  barrier.report(report("base_station", 0.015, 0.0205));
  EXPECT_EQ(barrier.blocking(0.020, 0.021, 0.0), "");
  EXPECT_NE(barrier.blocking(0.021, 0.022, 0.0), "");
  // No next instant: it is never waited for on that account.
  barrier.report(report("base_station", 0.021, 0.0));
  EXPECT_EQ(barrier.blocking(100.0, 100.0 + kDt, 0.0), "");
}

TEST(LockstepBarrier, HoldsAChainOfConsumersItDoesNotKnowWithinTheSlack) {
  qs::LockstepBarrier barrier(5.0, 0.004);
  // Each joins (its first report) before anything is produced on its input.
  barrier.report(report("base_station", 0.0, 0.0, {{"quad/mocap", 0.0}}, {{"quad/attitude_cmd", 0.0}}));
  barrier.report(report("radio_link", 0.0, 0.0, {{"quad/attitude_cmd", 0.0}}, {{"quad/onboard/attitude_cmd", 0.0}}));
  barrier.report(report("onboard", 0.0, 0.0, {{"quad/onboard/attitude_cmd", 0.0}}));
  barrier.setTime(0.013);
  barrier.produced("quad/mocap", 0.005);  // captured at 5 ms, released at 13 ms
  EXPECT_EQ(barrier.blocking(0.013, 0.014, 0.0), "");  // owed, within the slack
  EXPECT_EQ(barrier.blocking(0.016, 0.017, 0.0), "");
  EXPECT_NE(barrier.blocking(0.017, 0.018, 0.0).find("base_station (quad/mocap)"), std::string::npos);
  // The base station handles the pose and publishes command 1 in the same callback.
  barrier.setTime(0.017);
  barrier.report(report("base_station", 0.017, 0.0, {{"quad/mocap", 0.005}}, {{"quad/attitude_cmd", 1}}));
  EXPECT_EQ(barrier.blocking(0.017, 0.018, 0.0), "");
  const std::string waiting = barrier.blocking(0.021, 0.022, 0.0);
  EXPECT_NE(waiting.find("radio_link (quad/attitude_cmd)"), std::string::npos) << waiting;
  EXPECT_EQ(waiting.find("base_station"), std::string::npos) << waiting;
  barrier.setTime(0.021);
  barrier.report(report("radio_link", 0.021, 0.0, {{"quad/attitude_cmd", 1}}, {{"quad/onboard/attitude_cmd", 1}}));
  EXPECT_EQ(barrier.blocking(0.021, 0.022, 0.0), "");
  EXPECT_NE(barrier.blocking(0.025, 0.026, 0.0).find("onboard"), std::string::npos);
  barrier.report(report("onboard", 0.025, 0.0, {{"quad/onboard/attitude_cmd", 1}}));
  EXPECT_EQ(barrier.blocking(0.025, 0.026, 0.0), "");
  // A packet the link drops is consumed but not produced: the onboard owes nothing for it.
  barrier.setTime(0.030);
  barrier.report(report("base_station", 0.030, 0.0, {{"quad/mocap", 0.015}}, {{"quad/attitude_cmd", 2}}));
  barrier.report(report("radio_link", 0.030, 0.0, {{"quad/attitude_cmd", 2}}, {{"quad/onboard/attitude_cmd", 1}}));
  EXPECT_EQ(barrier.blocking(0.040, 0.041, 0.0), "");
}

TEST(LockstepBarrier, DataIsSettledBeforeAnyReportersInstant) {
  qs::LockstepBarrier barrier(5.0, 0.004);
  barrier.report(report("base_station", 0.0, 0.010, {{"quad/mocap", 0.0}}));
  barrier.report(report("target_tracker", 0.0, 0.0, {{"target/mocap", 0.0}}));
  barrier.setTime(0.008);
  barrier.produced("quad/mocap", 0.003);
  barrier.produced("target/mocap", 0.003);
  EXPECT_EQ(barrier.blocking(0.008, 0.009, 0.0), "");
  // The step to 10 ms reaches the base station's tick: every consumer settles first, within the slack or not.
  const std::string waiting = barrier.blocking(0.009, 0.010, 0.0);
  EXPECT_NE(waiting.find("base_station (quad/mocap)"), std::string::npos) << waiting;
  EXPECT_NE(waiting.find("target_tracker (target/mocap)"), std::string::npos) << waiting;
}

TEST(LockstepBarrier, AConsumerOwesOnlyWhatIsProducedAfterItJoined) {
  qs::LockstepBarrier barrier(5.0, 0.0);
  barrier.produced("target/mocap", 0.5);  // before the tracker's subscription was connected
  barrier.report(report("target_tracker", 0.5, 0.0, {{"target/mocap", 0.0}}));
  EXPECT_EQ(barrier.blocking(0.5, 0.501, 0.0), "");
  barrier.produced("target/mocap", 0.505);
  EXPECT_NE(barrier.blocking(0.51, 0.511, 0.0), "");
  barrier.report(report("target_tracker", 0.51, 0.0, {{"target/mocap", 0.505}}));
  EXPECT_EQ(barrier.blocking(0.51, 0.511, 0.0), "");
}

TEST(LockstepBarrier, ADeadReporterIsNoLongerWaitedForAndCountsAgainWhenItReports) {
  qs::LockstepBarrier barrier(2.0);
  barrier.report(report("base_station", 1.0, 1.01));
  EXPECT_NE(barrier.blocking(1.01, 1.011, 100.0), "");
  EXPECT_NE(barrier.blocking(1.01, 1.011, 101.9), "");  // owing for 1.9 s wall: still waited for
  EXPECT_TRUE(barrier.newlyDead().empty());
  EXPECT_EQ(barrier.blocking(1.01, 1.011, 102.1), "");  // 2.1 s: declared dead
  EXPECT_EQ(barrier.newlyDead(), std::vector<std::string>{"base_station"});
  EXPECT_TRUE(barrier.newlyDead().empty());  // reported once
  EXPECT_EQ(barrier.blocking(5.0, 5.001, 103.0), "");
  barrier.report(report("base_station", 5.0, 5.01));  // restarted
  EXPECT_NE(barrier.blocking(5.01, 5.011, 104.0), "");
  // Owing is timed from when it began: a reporter that keeps answering is never declared dead.
  for (double wall = 104.0; wall < 120.0; wall += 1.0) {
    const double t = 5.0 + wall * 1e-3;
    barrier.report(report("base_station", t, t + 1e-3));
    EXPECT_EQ(barrier.blocking(t, t + kDt, wall), "");
  }
  EXPECT_TRUE(barrier.newlyDead().empty());
}

TEST(LockstepBarrier, NamesTheExpectedNodesThatHaveNotReported) {
  qs::LockstepBarrier barrier;
  EXPECT_EQ(barrier.missing({"/mission", "/quad/base_station"}), "/mission, /quad/base_station");
  barrier.report(report("/mission", 0.0, 0.001));
  EXPECT_EQ(barrier.missing({"/mission", "/quad/base_station"}), "/quad/base_station");
  barrier.report(report("/quad/base_station", 0.0, 0.0));
  EXPECT_EQ(barrier.missing({"/mission", "/quad/base_station"}), "");
}
