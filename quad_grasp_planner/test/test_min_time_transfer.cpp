// Minimum-time transfers (thesis Alg. 2): the result is feasible under an independent dense check,
// a slightly shorter duration is not, infeasible requests say why.
#include <gtest/gtest.h>

#include <limits>

#include "quad_grasp_planner/closure.h"
#include "quad_grasp_planner/min_time_transfer.h"
#include "test_utils.h"

namespace quad_grasp_planner {
namespace {

class MinTimeTransferTest : public ::testing::TestWithParam<unsigned> {};

FlatBoundary hoverAt(const Eigen::Vector3d& p, double yaw) {
  FlatBoundary b;
  b.position = p;
  b.yaw = yaw;
  return b;
}

TEST_P(MinTimeTransferTest, HoverToHoverIsFeasibleAndMinimal) {
  testing::Random rng(GetParam());
  const VehicleParams v;
  const MinTimeTransferOptions options;
  const FlatBoundary a = hoverAt(rng.vector(4.0), rng.uniform(-3, 3));
  const FlatBoundary b = hoverAt(rng.vector(4.0), rng.uniform(-3, 3));
  const MinTimeTransferResult r = minTimeTransfer(v, a, b, options);
  ASSERT_TRUE(r.feasible) << r.message;
  // Independent dense check at 0.5 ms of the returned trajectory.
  const RotorViolation dense = denseTransferViolation(v, r.trajectory, 5e-4);
  EXPECT_LE(dense.value, 1e-6) << "T = " << r.duration << " at t = " << dense.time;
  EXPECT_GE(dense.min_force, v.min_rotor_force - 1e-6);
  EXPECT_LE(dense.max_force, v.max_rotor_force + 1e-6);
  // 0.5 % faster violates the limits: the duration is minimal (to the search's resolution).
  TransferTrajectory shorter;
  ASSERT_TRUE(shorter.create(a, b, r.duration * 0.995));
  EXPECT_GT(transferViolation(v, shorter, options).value, 0.0) << "T = " << r.duration;
  // A rest-to-rest transfer uses the limit somewhere: the binding force is at F_min or F_max.
  EXPECT_NEAR(std::max(dense.max_force - v.max_rotor_force, v.min_rotor_force - dense.min_force), 0.0, 0.05);
}

TEST_P(MinTimeTransferTest, NonHoverBoundariesAndWarmStart) {
  testing::Random rng(GetParam());
  const VehicleParams v;
  const MinTimeTransferOptions options;
  FlatBoundary a = hoverAt(Eigen::Vector3d(0, 4, 3), -2.35);
  FlatBoundary b = hoverAt(rng.vector(1.0), rng.uniform(-3, 3));
  b.velocity = rng.vector(1.0);
  b.acceleration = rng.vector(1.0);
  b.jerk = rng.vector(1.0);
  b.yaw_rate = rng.uniform(-0.5, 0.5);
  const MinTimeTransferResult r = minTimeTransfer(v, a, b, options);
  ASSERT_TRUE(r.feasible) << r.message;
  EXPECT_LE(denseTransferViolation(v, r.trajectory, 5e-4).value, 1e-6);
  const FlatOutput end = r.trajectory.evaluate(r.duration);
  EXPECT_LT((end.velocity - b.velocity).norm(), 1e-9);
  EXPECT_LT((end.jerk - b.jerk).norm(), 1e-9);
  // Started close to the optimum, the warm search lands on the same boundary with fewer evaluations.
  const MinTimeTransferResult warm = minTimeTransfer(v, a, b, options, r.duration * 1.01);
  ASSERT_TRUE(warm.feasible);
  EXPECT_NEAR(warm.duration, r.duration, 2 * options.tolerance);
  EXPECT_LT(warm.evaluations, r.evaluations);
}

TEST_P(MinTimeTransferTest, TrackedPeaksAreALowerBoundAndTheSearchAgreesWithoutThem) {
  testing::Random rng(GetParam());
  const VehicleParams v;
  MinTimeTransferOptions options;
  FlatBoundary a = hoverAt(rng.vector(4.0), rng.uniform(-3, 3));
  FlatBoundary b = hoverAt(rng.vector(4.0), rng.uniform(-3, 3));
  b.velocity = rng.vector(1.0);
  b.acceleration = rng.vector(1.0);
  const MinTimeTransferResult tracked = minTimeTransfer(v, a, b, options);
  ASSERT_TRUE(tracked.feasible) << tracked.message;
  // The peaks of the full check at T, tracked at nearby durations, never exceed the true maximum there
  // (a full check on a 100x finer grid stands in for it: a dense check in time would miss the left
  // limits at the knots, where forces jump): every tracked value is a sample of the violation.
  MinTimeTransferOptions fine_options = options;
  fine_options.samples = 100 * options.samples;
  TransferTrajectory tr;
  ASSERT_TRUE(tr.create(a, b, tracked.duration));
  std::vector<ViolationPeak> peaks;
  const double at_t = transferViolation(v, tr, options, &peaks).value;
  ASSERT_FALSE(peaks.empty());
  for (double scale : {0.97, 0.99, 1.0, 1.01, 1.03}) {
    std::vector<ViolationPeak> moving = peaks;
    ASSERT_TRUE(tr.create(a, b, scale * tracked.duration));
    const double fine = transferViolation(v, tr, fine_options).value;
    const double lower = trackedTransferViolation(v, tr, options, &moving);
    EXPECT_LE(lower, fine + 1e-7) << "scale " << scale;
    if (scale == 1.0) {
      EXPECT_GE(lower, at_t - 1e-12);  // re-found at least where the full check put them
    }
  }
  // Without tracking every check is full: the same boundary to the tolerance, with more samples.
  options.track_peaks = false;
  const MinTimeTransferResult untracked = minTimeTransfer(v, a, b, options);
  ASSERT_TRUE(untracked.feasible);
  EXPECT_NEAR(tracked.duration, untracked.duration, 4 * options.tolerance);
  EXPECT_LE(tracked.violation, 0.0);
}

TEST(MinTimeTransfer, RepairMakesATooShortTransferPassTheDenseCheck) {
  const VehicleParams v;
  const MinTimeTransferOptions options;
  const FlatBoundary a = hoverAt(Eigen::Vector3d(0, 4, 3), -2.35), b = hoverAt(Eigen::Vector3d(1, -3, 2), 0.5);
  const MinTimeTransferResult good = minTimeTransfer(v, a, b, options);
  ASSERT_TRUE(good.feasible);
  MinTimeTransferResult short_one = good;
  short_one.duration = 0.97 * good.duration;
  ASSERT_TRUE(short_one.trajectory.create(a, b, short_one.duration));
  ASSERT_GT(denseTransferViolation(v, short_one.trajectory, 1e-3).value, 0.0);
  const MinTimeTransferResult repaired = repairTransfer(v, a, b, options, short_one, 1e-3);
  ASSERT_TRUE(repaired.feasible);
  EXPECT_LE(denseTransferViolation(v, repaired.trajectory, 1e-3).value, 0.0);
  EXPECT_GT(repaired.duration, short_one.duration);
  EXPECT_LT(repaired.duration, 1.01 * good.duration);
  // Its violation is the dense check's at its duration, and a tolerance shorter fails that check.
  EXPECT_DOUBLE_EQ(repaired.violation, denseTransferViolation(v, repaired.trajectory, 1e-3).value);
  TransferTrajectory shorter;
  ASSERT_TRUE(shorter.create(a, b, repaired.duration - options.tolerance));
  EXPECT_GT(denseTransferViolation(v, shorter, 1e-3).value, 0.0);
  // A transfer that already passes comes back unchanged, with the dense violation.
  const MinTimeTransferResult unchanged = repairTransfer(v, a, b, options, good, 1e-3);
  EXPECT_EQ(unchanged.duration, good.duration);
  EXPECT_DOUBLE_EQ(unchanged.violation, denseTransferViolation(v, good.trajectory, 1e-3).value);
}

// The section 6.6 approach (hover at (0, -10, 2) to the zeta_g = 0, xi_g = 0.4 circle; no duration
// keeps the 1 N margin). Settled, the search's least violation is its scan's by the full check: its coarse
// checks are lower bounds, and the smallest of them was a long, wandering transfer near T_hi (19 N at 30 s,
// where 8 samples missed its peaks). leastViolatingTransfer refines it between scan points: no worse than
// any duration of a 1 % sweep.
TEST(MinTimeTransfer, TheLeastViolatingTransferIsNoWorseThanAnySweptDuration) {
  VehicleParams v;
  v.min_rotor_force += 1.0;
  v.max_rotor_force -= 1.0;
  ClosureParams p;
  p.closure_class = ClosureClass::kHorizontal;
  p.xi = 0.4;
  p.duration = 0.2;
  ClosureTrajectory circle;
  ASSERT_EQ(circle.create(VehicleParams(), p, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()), "");
  circle.setYawReference(0.0);
  const FlatBoundary a = hoverAt(Eigen::Vector3d(0, -10, 2), 0.0);
  const FlatBoundary b = FlatBoundary::fromFlatOutput(circle.evaluate(0.0));
  const MinTimeTransferOptions options;
  MinTimeTransferOptions settled = options;
  settled.settle_least_violation = true;
  const MinTimeTransferResult searched = minTimeTransfer(v, a, b, settled);
  ASSERT_FALSE(searched.feasible);
  // What the global and local searches rank by: the full check at the smallest coarse one, never below.
  const MinTimeTransferResult coarse_led = minTimeTransfer(v, a, b, options);
  EXPECT_GE(coarse_led.violation, searched.violation - 1e-12);
  const MinTimeTransferResult least = leastViolatingTransfer(v, a, b, options);
  ASSERT_FALSE(least.feasible);
  EXPECT_NE(least.message.find("least violation"), std::string::npos) << least.message;
  EXPECT_NEAR(least.trajectory.duration(), least.duration, 1e-12);
  EXPECT_NEAR(transferViolation(v, least.trajectory, options).value, least.violation, 1e-9);
  EXPECT_LE(least.violation, searched.violation + 1e-12) << "search: " << searched.message;
  EXPECT_NEAR(transferViolation(v, searched.trajectory, options).value, searched.violation, 1e-9);
  EXPECT_NE(searched.message.find(std::to_string(searched.violation).substr(0, 4)), std::string::npos)
      << searched.message;
  double swept = std::numeric_limits<double>::infinity();
  for (double T = options.min_duration; T <= options.max_duration; T *= 1.01) {
    TransferTrajectory t;
    ASSERT_TRUE(t.create(a, b, T));
    swept = std::min(swept, transferViolation(v, t, options).value);
  }
  EXPECT_LE(least.violation, swept + 0.01);
  EXPECT_LE(searched.violation, swept + 0.5) << "the scan's grid is 18 % in T";
}

TEST(MinTimeTransfer, InfeasibleRequestsSayWhy) {
  const VehicleParams v;
  MinTimeTransferOptions options;
  options.max_duration = 0.5;  // far too short for 40 m
  const MinTimeTransferResult r =
      minTimeTransfer(v, hoverAt(Eigen::Vector3d::Zero(), 0), hoverAt(Eigen::Vector3d(40, 0, 0), 0), options);
  EXPECT_FALSE(r.feasible);
  EXPECT_GT(r.violation, 0.0);
  EXPECT_NE(r.message.find("no feasible transfer duration in [0.05, 0.5] s"), std::string::npos) << r.message;
  // The least violation it reports is the full check's at the duration it reports, not the scan's
  // coarse lower bound.
  TransferTrajectory at;
  ASSERT_TRUE(at.create(hoverAt(Eigen::Vector3d::Zero(), 0), hoverAt(Eigen::Vector3d(40, 0, 0), 0), r.duration));
  EXPECT_DOUBLE_EQ(r.violation, transferViolation(v, at, options).value);
}

INSTANTIATE_TEST_SUITE_P(Seeds, MinTimeTransferTest, ::testing::ValuesIn(testing::seeds()));

}  // namespace
}  // namespace quad_grasp_planner
