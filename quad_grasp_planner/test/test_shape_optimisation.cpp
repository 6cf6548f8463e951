// The larger transfer search space: transfers with extra control points keep their boundary data, the
// least-squares refit reproduces a transfer, and the shape optimisation shortens a minimum-time transfer
// of the thesis' space while every rotor force stays within the limits and the tilt within its bound.
#include <gtest/gtest.h>

#include <cstdio>
#include <numeric>

#include "quad_grasp_planner/closure.h"
#include "quad_grasp_planner/geometry.h"
#include "quad_grasp_planner/grasp_planner.h"
#include "quad_grasp_planner/min_time_transfer.h"
#include "quad_grasp_planner/shape_optimisation.h"
#include "shape_constraints.h"
#include "shape_test_problem.h"
#include "test_utils.h"

namespace quad_grasp_planner {
namespace {

FlatBoundary movingState(testing::Random& rng) { return testing::movingBoundary(rng); }

// From hover at (0, 4, 3) to hover at (0, -4, 3) turned by 0.5 rad, and the thesis' minimum-time transfer.
struct AcrossTheRoom {
  FlatBoundary a, b;
  MinTimeTransferResult thesis;
};
AcrossTheRoom acrossTheRoom(const VehicleParams& v) {
  AcrossTheRoom r;
  r.a.position = Eigen::Vector3d(0, 4, 3);
  r.b.position = Eigen::Vector3d(0, -4, 3);
  r.b.yaw = 0.5;
  r.thesis = minTimeTransfer(v, r.a, r.b, MinTimeTransferOptions());
  return r;
}

// The across-the-room transfer shaped with k + j extra points (the evaluation limits decide, not the clock).
struct ShapedAcross {
  AcrossTheRoom room;
  ShapeOptions options;
  ShapeResult result;
};
ShapedAcross shapeAcrossTheRoom(const VehicleParams& v, int k, int j) {
  ShapedAcross s{acrossTheRoom(v), ShapeOptions(), ShapeResult()};
  EXPECT_TRUE(s.room.thesis.feasible) << s.room.thesis.message;
  s.options.extra_control_points = k;
  s.options.extra_yaw_points = j;
  s.options.time_budget = 60.0;
  s.result = optimiseTransferShape(v, s.room.a, s.room.b, s.room.thesis.trajectory, s.options, 1e-3);
  return s;
}

// And shaped once more with one option changed (`tweak`): both must shorten the thesis' transfer.
struct ShapedTwice : ShapedAcross {
  ShapeResult tweaked;
};
template <class Tweak>
ShapedTwice shapeAcrossTheRoomTwice(const VehicleParams& v, int k, int j, Tweak tweak) {
  ShapedTwice s{shapeAcrossTheRoom(v, k, j), ShapeResult()};
  tweak(&s.options);
  s.tweaked = optimiseTransferShape(v, s.room.a, s.room.b, s.room.thesis.trajectory, s.options, 1e-3);
  EXPECT_TRUE(s.result.improved) << s.result.message;
  EXPECT_TRUE(s.tweaked.improved) << s.tweaked.message;
  return s;
}

// Every rotor force within the limits and the tilt within max_tilt, by an independent dense check at 0.5 ms.
void expectWithinTheLimits(const VehicleParams& v, const TransferTrajectory& t, double max_tilt) {
  const RotorViolation dense = denseTransferViolation(v, t, 5e-4);
  EXPECT_GE(dense.min_force, v.min_rotor_force - 1e-3);
  EXPECT_LE(dense.max_force, v.max_rotor_force + 1e-3);
  EXPECT_LE(maxTransferTilt(v, t, 5e-4), max_tilt + 1e-3);
}

void expectBoundary(const FlatOutput& f, const FlatBoundary& b, double tolerance) {
  EXPECT_LT((f.position - b.position).norm(), tolerance);
  EXPECT_LT((f.velocity - b.velocity).norm(), tolerance);
  EXPECT_LT((f.acceleration - b.acceleration).norm(), tolerance);
  EXPECT_LT((f.jerk - b.jerk).norm(), tolerance);
  EXPECT_NEAR(f.yaw, b.yaw, tolerance);
  EXPECT_NEAR(f.yaw_rate, b.yaw_rate, tolerance);
}

class ExtraControlPoints : public ::testing::TestWithParam<int> {};

TEST_P(ExtraControlPoints, KeepTheBoundaryDataAndAreC3WithAFiniteDifferenceDerivative) {
  testing::Random rng(7 + GetParam());
  const FlatBoundary a = movingState(rng), b = movingState(rng);
  TransferTrajectory::InteriorPoints interior(GetParam(), 3);
  for (int i = 0; i < GetParam(); ++i) interior.row(i) = rng.vector(4.0).transpose();
  TransferTrajectory t;
  ASSERT_TRUE(t.create(a, b, 2.5, interior));
  EXPECT_EQ(t.spans(), TransferTrajectory::kPositionSpans + GetParam());
  EXPECT_EQ(t.interiorKnotTimes().size(), static_cast<size_t>(t.spans() - 1));
  expectBoundary(t.evaluate(0.0), a, 1e-9);
  expectBoundary(t.evaluate(2.5), b, 1e-8);
  // Velocity is the derivative of position, and jerk continuous across every interior knot.
  const double h = 1e-6;
  for (double time : {0.3, 1.1, 1.9}) {
    const Eigen::Vector3d fd = (t.evaluate(time + h).position - t.evaluate(time - h).position) / (2 * h);
    EXPECT_LT((fd - t.evaluate(time).velocity).norm(), 1e-6);
  }
  for (double knot : t.interiorKnotTimes()) {
    // (snap is bounded, so a jump of 1e-3 over 2 ns would be one)
    EXPECT_LT((t.evaluate(knot - 1e-9).jerk - t.evaluate(knot + 1e-9).jerk).norm(), 1e-3) << "at " << knot;
  }
  // It is the B-spline it says it is.
  const BSpline spline = t.positionSpline();
  for (double time : {0.2, 1.3, 2.4}) {
    EXPECT_LT((spline.evaluate(time, 0).row(0).transpose() - t.evaluate(time).position).norm(), 1e-9);
  }
}

INSTANTIATE_TEST_SUITE_P(Counts, ExtraControlPoints, ::testing::Values(1, 4, 12, 24));

// Non-uniform knots (span widths): the same boundary data, C^3 across every knot, the B-spline it says it
// is, and uniform widths give the uniform transfer.
TEST(NonUniformKnots, KeepTheBoundaryDataAndAreC3AndTheBSplineTheySay) {
  testing::Random rng(17);
  const FlatBoundary a = movingState(rng), b = movingState(rng);
  for (int extra : {0, 3, 12}) {
    TransferTrajectory::InteriorPoints interior(extra, 3);
    for (int i = 0; i < extra; ++i) interior.row(i) = rng.vector(4.0).transpose();
    const TransferTrajectory::InteriorYaw yaw = TransferTrajectory::InteriorYaw::Constant(2, 0.5);
    std::vector<double> widths(TransferTrajectory::kPositionSpans + extra);
    for (double& w : widths) w = rng.uniform(0.1, 3.0);
    TransferTrajectory t, uniform, same;
    ASSERT_TRUE(t.create(a, b, 2.5, interior, yaw, widths));
    EXPECT_FALSE(t.uniformKnots());
    expectBoundary(t.evaluate(0.0), a, 1e-8);
    expectBoundary(t.evaluate(2.5), b, 1e-7);
    const std::vector<double> knots = t.interiorKnotTimes();
    ASSERT_EQ(knots.size(), widths.size() - 1);
    const double total = std::accumulate(widths.begin(), widths.end(), 0.0);
    EXPECT_NEAR(knots.front(), 2.5 * widths.front() / total, 1e-12);
    for (double knot : knots) {
      EXPECT_LT((t.evaluate(knot - 1e-9).jerk - t.evaluate(knot + 1e-9).jerk).norm(), 1e-3) << "at " << knot;
      EXPECT_LT((t.evaluate(knot - 1e-9).acceleration - t.evaluate(knot + 1e-9).acceleration).norm(),
                1e-8 * std::max(1.0, t.evaluate(knot).jerk.norm()));
    }
    const BSpline spline = t.positionSpline();
    for (double time : {0.05, 0.9, 1.7, 2.45}) {
      const Eigen::MatrixXd d = spline.evaluate(time, 4);
      const FlatOutput f = t.evaluate(time);
      EXPECT_LT((d.row(0).transpose() - f.position).norm(), 1e-8) << "at " << time;
      EXPECT_LT((d.row(2).transpose() - f.acceleration).norm(), 1e-6) << "at " << time;
      EXPECT_LT((d.row(4).transpose() - f.snap).norm(), 1e-4 * std::max(1.0, f.snap.norm())) << "at " << time;
    }
    ASSERT_TRUE(uniform.create(a, b, 2.5, interior, yaw));
    ASSERT_TRUE(same.create(a, b, 2.5, interior, yaw, std::vector<double>(widths.size(), 2.0)));
    for (double time : {0.3, 1.25, 2.2}) {
      EXPECT_LT((uniform.evaluate(time).snap - same.evaluate(time).snap).norm(), 1e-6);
      EXPECT_LT((uniform.evaluate(time).position - same.evaluate(time).position).norm(), 1e-10);
    }
  }
  TransferTrajectory bad;
  std::string why;
  EXPECT_FALSE(bad.create(a, b, 2.0, TransferTrajectory::InteriorPoints(), TransferTrajectory::InteriorYaw(),
                          {1.0, 0.0, 1.0, 1.0}, &why));
  EXPECT_NE(why.find("span widths"), std::string::npos);
  EXPECT_FALSE(bad.create(a, b, 2.0, TransferTrajectory::InteriorPoints(), TransferTrajectory::InteriorYaw(),
                          {1.0, 1.0, 1.0}, &why));
}

// Extra yaw points keep the yaw's boundary data; the yaw stays C^1 across its knots.
TEST(ExtraControlPoints, OfTheYawKeepItsBoundaryDataAndAreC1) {
  testing::Random rng(11);
  const FlatBoundary a = movingState(rng), b = movingState(rng);
  for (int extra_yaw : {1, 5, 24}) {
    TransferTrajectory::InteriorYaw yaw(extra_yaw);
    for (int i = 0; i < extra_yaw; ++i) yaw(i) = rng.uniform(-3, 3);
    TransferTrajectory t;
    ASSERT_TRUE(t.create(a, b, 2.0, TransferTrajectory::InteriorPoints::Zero(2, 3), yaw));
    EXPECT_EQ(t.yawSpans(), TransferTrajectory::kYawSpans + extra_yaw);
    expectBoundary(t.evaluate(0.0), a, 1e-9);
    expectBoundary(t.evaluate(2.0), b, 1e-8);
    for (int k = 1; k < t.yawSpans(); ++k) {
      const double knot = 2.0 * k / t.yawSpans();
      EXPECT_NEAR(t.evaluate(knot - 1e-9).yaw_rate, t.evaluate(knot + 1e-9).yaw_rate, 1e-5) << "at " << knot;
    }
    const double h = 1e-6, time = 0.77;
    EXPECT_NEAR((t.evaluate(time + h).yaw - t.evaluate(time - h).yaw) / (2 * h), t.evaluate(time).yaw_rate, 1e-6);
    EXPECT_NEAR((t.evaluate(time + h).yaw_rate - t.evaluate(time - h).yaw_rate) / (2 * h),
                t.evaluate(time).yaw_acceleration, 1e-5);
    // The refit of this transfer with as many yaw points is itself.
    const TransferTrajectory refit = t.withExtraPoints(2, extra_yaw);
    EXPECT_LT(std::abs(refit.evaluate(time).yaw - t.evaluate(time).yaw), 1e-8);
  }
}

// A C^4 transfer's constraint samples: its rotor forces are continuous across every knot (so a left limit
// there would repeat the knot's sample), and its grid holds each knot once and every C^3 grid's instant.
TEST(SampleGrid, AC4TransferIsSampledOnceAtEachKnotWhereItsForcesAreContinuous) {
  const VehicleParams v;
  testing::Random rng(17);
  FlatBoundary a, b;
  a.position = Eigen::Vector3d(0, 3, 2);
  b.position = Eigen::Vector3d(1, -3, 2.5);
  b.velocity = Eigen::Vector3d(0, -1, 0);
  b.yaw = 0.8;
  TransferTrajectory thesis;
  ASSERT_TRUE(thesis.create(a, b, 2.5, TransferTrajectory::Continuity::kC4));
  for (const auto [extra, extra_yaw] : {std::pair{6, 8}, std::pair{6, 5}}) {  // knots aligned, and not
    const TransferTrajectory fitted = thesis.withExtraPoints(extra, extra_yaw, TransferTrajectory::Continuity::kC4);
    TransferTrajectory::InteriorPoints points = fitted.interiorPoints();
    TransferTrajectory::InteriorYaw yaw = fitted.interiorYaw();
    for (int i = 0; i < extra; ++i) {
      for (int k = 0; k < 3; ++k) points(i, k) += rng.uniform(-0.1, 0.1);
    }
    for (int i = 0; i < extra_yaw; ++i) yaw(i) += rng.uniform(-0.2, 0.2);
    TransferTrajectory t;
    ASSERT_TRUE(t.create(a, b, 2.5, points, yaw, {}, TransferTrajectory::Continuity::kC4));
    const std::vector<double> c3 = detail::sampleGrid(t.spans(), t.yawSpans(), 3);
    const std::vector<double> c4 = detail::sampleGrid(t.spans(), t.yawSpans(), 3, {}, false);
    for (size_t i = 1; i < c4.size(); ++i) EXPECT_GT(c4[i] - c4[i - 1], 1e-9) << "a repeated sample at " << c4[i];
    EXPECT_EQ(c4.front(), 0.0);
    EXPECT_EQ(c4.back(), 1.0);
    double largest_step = 0.0;
    for (double s : c3) {
      const double nearest = *std::min_element(c4.begin(), c4.end(), [s](double x, double y) {
        return std::abs(x - s) < std::abs(y - s);
      });
      EXPECT_LT(std::abs(nearest - s), 1e-11) << "the C^3 grid's " << s << " is not in the C^4 one";
      if (nearest == s) continue;  // a left limit: the forces there are the knot's
      VehicleState left, at;
      ASSERT_EQ(flatToState(v, t.evaluateNormalised(s), &left), FlatMapStatus::kOk);
      ASSERT_EQ(flatToState(v, t.evaluateNormalised(nearest), &at), FlatMapStatus::kOk);
      largest_step = std::max(largest_step, (left.rotor_forces - at.rotor_forces).cwiseAbs().maxCoeff());
    }
    EXPECT_LT(largest_step, 1e-6) << extra << " + " << extra_yaw << " points: the forces step at a knot [N]";
    // Aligned knots (as many position spans as yaw spans): one sample per knot, none added for the yaw's.
    if (t.spans() == t.yawSpans()) EXPECT_EQ(c4.size(), static_cast<size_t>(3 * t.spans() + 1));
  }
}

// The shape optimisation's constraint Jacobian (chain rule through the spline basis and the flat map)
// against central differences of the constraint values in every variable; `values` gets the constraints at z.
void expectTheJacobianMatchesFiniteDifferences(testing::ShapeTestProblem& p, std::vector<double>* values) {
  const int m = p.rows();
  std::vector<double> jacobian(static_cast<size_t>(m) * p.n), plus(m), minus(m);
  values->resize(m);
  p.constraints.constraints(p.z.data(), values->data(), jacobian.data());
  double worst = 0.0, scale = 0.0;
  for (int j = 0; j < p.n; ++j) {
    const auto [zp, zm] = p.around(j, 1e-5);
    p.constraints.constraints(zp.data(), plus.data());
    p.constraints.constraints(zm.data(), minus.data());
    for (int r = 0; r < m; ++r) {
      const double fd = (plus[r] - minus[r]) / (2 * p.step(j, 1e-5));
      worst = std::max(worst, std::abs(fd - jacobian[static_cast<size_t>(r) * p.n + j]));
      scale = std::max(scale, std::abs(fd));
    }
  }
  EXPECT_GT(scale, 1.0) << "the constraints depend on the variables";
  EXPECT_LT(worst, 1e-4 * scale) << "largest derivative " << scale;
}

TEST(ShapeOptimisation, TheConstraintJacobianMatchesFiniteDifferences) {
  testing::ShapeTestProblem p(5);
  ASSERT_TRUE(p.valid);
  std::vector<double> values;
  expectTheJacobianMatchesFiniteDifferences(p, &values);
}

// And with a motor lag: the rotor rows bound F + tau dF/dt, a forward difference through a second sample.
TEST(ShapeOptimisation, TheConstraintJacobianWithAMotorLagMatchesFiniteDifferences) {
  testing::ShapeTestProblem p(6);
  ASSERT_TRUE(p.valid);
  p.constraints.motor_lag = 0.02;
  p.constraints.lag_step = 0.002 / p.z[0];
  p.constraints.prepareBasis();
  std::vector<double> values;
  expectTheJacobianMatchesFiniteDifferences(p, &values);
  const int m = p.rows();
  std::vector<double> unlagged(m);
  // The rows are not the forces' own: somewhere the forces change fast enough for tau dF/dt to count.
  p.constraints.motor_lag = 0.0;
  p.constraints.prepareBasis();
  p.constraints.constraints(p.z.data(), unlagged.data());
  double moved = 0.0;
  for (int r = 0; r < m; ++r) moved = std::max(moved, std::abs(values[r] - unlagged[r]));
  EXPECT_GT(moved, 0.05);
}

// Uniform knots cannot hold the thesis' four spans exactly; the fit closes in as points are added.
TEST(ExtraControlPoints, TheRefitOfAThesisTransferApproachesIt) {
  testing::Random rng(3);
  const FlatBoundary a = movingState(rng), b = movingState(rng);
  TransferTrajectory thesis;
  ASSERT_TRUE(thesis.create(a, b, 3.0));
  double previous = 1e9;
  for (int extra : {2, 6, 12}) {
    const TransferTrajectory refit = thesis.withExtraPoints(extra);
    EXPECT_EQ(refit.interiorPoints().rows(), extra);
    double worst = 0.0;
    for (double time = 0.0; time <= 3.0; time += 0.01) {
      worst = std::max(worst, (refit.evaluate(time).position - thesis.evaluate(time).position).norm());
    }
    EXPECT_LT(worst, previous) << extra << " extra points";
    previous = worst;
  }
  EXPECT_LT(previous, 2e-3) << "with 12 extra points [m]";
}

TEST(ShapeOptimisation, ShortensAThesisTransferWithinTheLimitsAndDeterministically) {
  const VehicleParams v;
  const auto [a, b, thesis] = acrossTheRoom(v);
  ASSERT_TRUE(thesis.feasible) << thesis.message;
  ShapeOptions options;
  options.extra_control_points = 4;
  const ShapeResult r = optimiseTransferShape(v, a, b, thesis.trajectory, options, 1e-3);
  ASSERT_TRUE(r.improved) << r.message;
  EXPECT_LT(r.trajectory.duration(), 0.9 * thesis.duration) << r.message;
  expectWithinTheLimits(v, r.trajectory, options.max_tilt);
  expectBoundary(r.trajectory.evaluate(0.0), a, 1e-9);
  expectBoundary(r.trajectory.evaluate(r.trajectory.duration()), b, 1e-8);
  const ShapeResult again = optimiseTransferShape(v, a, b, thesis.trajectory, options, 1e-3);
  EXPECT_EQ(again.trajectory.duration(), r.trajectory.duration()) << "deterministic";
}

// With the far constraint rows screened out of each SLSQP round (ShapeOptions::screen_rows), the answer
// still keeps every limit at the dense check's resolution, and is about as short.
TEST(ShapeOptimisation, ScreenedConstraintRowsKeepTheLimits) {
  const VehicleParams v;
  const ShapedTwice s = shapeAcrossTheRoomTwice(v, 8, 4, [](ShapeOptions* o) { o->screen_rows = 6.0; });
  const ShapeResult &all = s.result, &screened = s.tweaked;
  const ShapeOptions& options = s.options;
  ASSERT_TRUE(all.improved && screened.improved);
  expectWithinTheLimits(v, screened.trajectory, options.max_tilt);
  EXPECT_LT(screened.trajectory.duration(), 1.1 * all.trajectory.duration());
  std::printf("8 + 4 points: %.4f s with every row, %.4f s screened (%d and %d SLSQP evaluations)\n",
              all.trajectory.duration(), screened.trajectory.duration(), all.iterations, screened.iterations);
}

// shape_approach = false: a fixed meeting's approach stays the thesis' transfer, only the departure is
// reshaped.
TEST(ShapeOptimisation, WithoutTheApproachOnlyTheDepartureIsReshaped) {
  const VehicleParams v;
  const PlanRequest req = testing::thesisRequest(1.0, "local");
  const PlanResult thesis = GraspPlanner(v).plan(req);
  PlannerOptions options;
  options.shape.extra_control_points = 4;
  options.shape_approach = false;
  const PlanResult shaped = GraspPlanner(v, options).plan(req);
  ASSERT_TRUE(thesis.success) << thesis.message;
  ASSERT_TRUE(shaped.success) << shaped.message;
  EXPECT_EQ(shaped.approach_duration, thesis.approach_duration);
  EXPECT_EQ(shaped.approach.interiorPoints().rows(), 0);
  EXPECT_EQ(shaped.depart.interiorPoints().rows(), 4);
  EXPECT_LT(shaped.depart_duration, thesis.depart_duration - 0.1);
  EXPECT_LE(shaped.max_violation, 1e-6);
}

// ShapeOptions::margin keeps the shaped transfer further inside the limits: more headroom for the
// feedback at the lower limit (the one these transfers ride), for a transfer still shorter than the thesis'.
TEST(ShapeOptimisation, AShapeMarginLeavesHeadroom) {
  const VehicleParams v;
  const ShapedTwice s = shapeAcrossTheRoomTwice(v, 4, 4, [](ShapeOptions* o) { o->margin = 0.5; });
  const ShapeResult &tight = s.result, &roomy = s.tweaked;
  const ShapeOptions& options = s.options;
  const MinTimeTransferResult& thesis = s.room.thesis;
  ASSERT_TRUE(tight.improved && roomy.improved);
  const double tight_low = denseTransferViolation(v, tight.trajectory, 5e-4).min_force;
  const double roomy_low = denseTransferViolation(v, roomy.trajectory, 5e-4).min_force;
  // (samples, 6 per span, keep the margin; between them the forces dip: 0.2 N of 0.5 kept here)
  EXPECT_GT(roomy_low, tight_low + 0.15) << "lowest rotor force [N]";
  EXPECT_GT(roomy.trajectory.duration(), tight.trajectory.duration());
  EXPECT_LT(roomy.trajectory.duration(), thesis.duration);
  expectWithinTheLimits(v, roomy.trajectory, options.max_tilt);
}

// A shape margin the transfer's own ends cannot leave (they hover nearer a limit than it asks): half of
// what they leave is kept instead, and the transfer is still shortened. Before, no shape could keep the
// margin at the first and last samples, and the search spent its whole budget finding that out (in
// flight, with the approach shaped, re-plans then came too late and grasps were missed).
TEST(ShapeOptimisation, AShapeMarginTheEndsCannotLeaveBecomesHalfOfWhatTheyLeave) {
  const VehicleParams v;
  const AcrossTheRoom room = acrossTheRoom(v);
  VehicleState hover;
  ASSERT_EQ(flatToState(v, room.a.toFlatOutput(), &hover), FlatMapStatus::kOk);
  const double left = std::min(hover.rotor_forces.minCoeff() - v.min_rotor_force,
                               v.max_rotor_force - hover.rotor_forces.maxCoeff());
  ShapeOptions options;
  options.extra_control_points = 4;
  options.extra_yaw_points = 4;
  options.time_budget = 60.0;
  options.margin = left + 0.5;
  const ShapeResult r = optimiseTransferShape(v, room.a, room.b, room.thesis.trajectory, options, 1e-3);
  ASSERT_TRUE(r.improved) << r.message;
  EXPECT_LT(r.trajectory.duration(), room.thesis.duration);
  expectWithinTheLimits(v, r.trajectory, options.max_tilt);
  const RotorViolation dense = denseTransferViolation(v, r.trajectory, 5e-4);
  // (half of what the ends leave at the samples; between them the forces dip a little)
  EXPECT_GT(dense.min_force - v.min_rotor_force, 0.4 * left) << "the margin kept [N]";
  std::printf("ends leave %.3f N, margin asked %.3f N: T %.4f s (thesis %.4f s), lowest force %.3f N, %d evaluations\n",
              left, options.margin, r.trajectory.duration(), room.thesis.duration, dense.min_force, r.iterations);
}

// A shaped transfer's free part (freeShape) rebuilds it between the same ends, and between moved ends
// keeps their boundary data while its interior points move with them.
TEST(TransferShape, RebuildsTheTransferAndMovesItsInteriorWithTheEnds) {
  const VehicleParams v;
  const auto [room, options, r] = shapeAcrossTheRoom(v, 4, 4);
  const auto& [a, b, thesis] = room;
  ASSERT_TRUE(r.improved) << r.message;
  const TransferShape shape = r.trajectory.freeShape();
  ASSERT_TRUE(shape.validate().empty()) << shape.validate();
  EXPECT_TRUE(thesis.trajectory.freeShape().empty()) << "the thesis' transfer has nothing free but T";
  TransferTrajectory same;
  ASSERT_TRUE(same.create(a, b, shape));
  for (double s = 0.0; s <= 1.0; s += 0.05) {
    const FlatOutput x = same.evaluateNormalised(s), y = r.trajectory.evaluateNormalised(s);
    EXPECT_LT((x.position - y.position).norm(), 1e-12);
    EXPECT_LT((x.snap - y.snap).norm(), 1e-9);
    EXPECT_NEAR(x.yaw, y.yaw, 1e-12);
  }
  FlatBoundary moved = a;
  moved.position += Eigen::Vector3d(0.1, -0.05, 0.02);
  moved.velocity = Eigen::Vector3d(0.3, 0.0, -0.1);
  moved.yaw += 0.1;
  TransferTrajectory t;
  ASSERT_TRUE(t.create(moved, b, shape));
  EXPECT_EQ(t.duration(), shape.duration);
  expectBoundary(t.evaluate(0.0), moved, 1e-9);
  expectBoundary(t.evaluate(t.duration()), b, 1e-8);
  const Eigen::Vector3d first = t.interiorPoints().row(0) - shape.interior.row(0);
  EXPECT_LT((first - 0.8 * Eigen::Vector3d(0.1, -0.05, 0.02)).norm(), 1e-12) << "point 1 of 4: 4/5 of the start's move";
  EXPECT_NEAR(t.interiorYaw()(3) - shape.interior_yaw(3), 0.2 * 0.1, 1e-12) << "yaw point 4 of 4: 1/5 of it";
  TransferShape broken = shape;
  broken.interior(1, 2) = std::nan("");
  std::string why;
  EXPECT_FALSE(t.create(a, b, broken, &why));
  EXPECT_NE(why.find("not finite"), std::string::npos) << why;
}

// A re-plan given the flown plan's departure (PlanRequest::depart_guess) shapes its departure from it:
// a few SLSQP rounds from where the flown one is, not a shaping from the thesis' transfer. The answer
// keeps the limits and is about the flown one; a guess of another space is not used; a broken one refused.
TEST(ShapeOptimisation, AReplanShapesTheDepartureFromTheFlownOne) {
  const VehicleParams v;
  PlannerOptions options;
  options.rotor_force_margin = 1.0;
  options.shape.extra_control_points = 4;
  options.shape.extra_yaw_points = 4;
  const GraspPlanner planner(v, options);
  const PlanResult flown = planner.plan(testing::thesisRequest(1.0, "global"));
  ASSERT_TRUE(flown.success) << flown.message;
  ASSERT_EQ(flown.depart.interiorPoints().rows(), 4);
  PlanRequest r = testing::thesisRequest(1.0, "fixed");
  const double t = 0.3;
  r.initial = FlatBoundary::fromFlatOutput(flown.evaluate(v, t).flat);
  r.target_position += Eigen::Vector3d(0.01, 0.0, 0.0);  // the target estimate moved by 1 cm
  r.guess = flown.closure;
  r.grasp_time_guess = flown.graspTime() - t;
  r.depart_duration_guess = flown.depart_duration;
  const PlanResult cold = planner.plan(r);
  r.depart_guess = flown.depart.freeShape();
  const PlanResult warm = planner.plan(r);
  ASSERT_TRUE(cold.success) << cold.message;
  ASSERT_TRUE(warm.success) << warm.message;
  EXPECT_NE(warm.message.find("departure shaped from the guess"), std::string::npos) << warm.message;
  EXPECT_EQ(cold.message.find("departure shaped from the guess"), std::string::npos) << cold.message;
  EXPECT_LE(warm.max_violation, 1e-6);
  expectWithinTheLimits(v, warm.depart, options.shape.max_tilt);
  EXPECT_NEAR(warm.depart_duration, flown.depart_duration, 0.05 * flown.depart_duration);
  EXPECT_LT(warm.depart_duration, 1.05 * cold.depart_duration);
  std::printf("departure: flown %.4f s, re-planned cold %.4f s (%.1f ms), from the flown one %.4f s (%.1f ms)\n",
              flown.depart_duration, cold.depart_duration, 1e3 * cold.planning_time, warm.depart_duration,
              1e3 * warm.planning_time);
  // A guess of another space (2 points, not 4) is not used: the departure is shaped as without one.
  PlannerOptions two = options;
  two.shape.extra_control_points = two.shape.extra_yaw_points = 2;
  const PlanResult other = GraspPlanner(v, two).plan(testing::thesisRequest(1.0, "global"));
  ASSERT_TRUE(other.success) << other.message;
  r.depart_guess = other.depart.freeShape();
  const PlanResult unused = planner.plan(r);
  ASSERT_TRUE(unused.success) << unused.message;
  EXPECT_EQ(unused.message.find("departure shaped from the guess"), std::string::npos) << unused.message;
  EXPECT_EQ(unused.depart_duration, cold.depart_duration);
  r.depart_guess = flown.depart.freeShape();
  r.depart_guess.interior(0, 0) = std::nan("");
  const PlanResult refused = planner.plan(r);
  EXPECT_FALSE(refused.success);
  EXPECT_NE(refused.message.find("depart_guess: it is not finite"), std::string::npos) << refused.message;
}

// The least room a transfer leaves beyond the rate margin over its constraint samples [N], and its fastest
// roll/pitch rate.
double spareBeyondTheRateMargin(const VehicleParams& v, const TransferTrajectory& t, const ShapeOptions& options,
                                double* fastest) {
  double least = HUGE_VAL;
  *fastest = 0.0;
  for (double s : detail::sampleGrid(t.spans(), t.yawSpans(), options.samples_per_span)) {
    VehicleState x;
    EXPECT_EQ(flatToState(v, t.evaluateNormalised(s), &x), FlatMapStatus::kOk);
    const double w2 = x.omega_B.head<2>().squaredNorm();
    *fastest = std::max(*fastest, std::sqrt(w2));
    for (int i = 0; i < 4; ++i) {
      least = std::min(least, std::min(x.rotor_forces[i] - v.min_rotor_force, v.max_rotor_force - x.rotor_forces[i]) -
                                  options.rate_margin * w2);
    }
  }
  return least;
}

// ShapeOptions::rate_margin: where the body turns fast the shaped transfer's samples keep that much more
// room per (rad/s)^2 of roll and pitch rate from both rotor limits, for a transfer still shorter than the
// thesis'; without it they ride the limits (back-off aside) whatever the rates.
TEST(ShapeOptimisation, ARateMarginLeavesRoomWhereTheBodyTurnsFast) {
  const VehicleParams v;
  const ShapedTwice s = shapeAcrossTheRoomTwice(v, 4, 4, [](ShapeOptions* o) { o->rate_margin = 0.2; });
  const ShapeResult &free = s.result, &kept = s.tweaked;
  const ShapeOptions& options = s.options;
  const MinTimeTransferResult& thesis = s.room.thesis;
  ASSERT_TRUE(free.improved && kept.improved);
  double w_free = 0.0, w_kept = 0.0;
  const double spare_free = spareBeyondTheRateMargin(v, free.trajectory, options, &w_free);
  const double spare_kept = spareBeyondTheRateMargin(v, kept.trajectory, options, &w_kept);
  EXPECT_GE(spare_kept, -1e-6) << "every sample keeps the rate margin";
  EXPECT_LT(spare_free, -0.1) << "without it, fast-turning samples sit closer to a limit than the margin asks";
  EXPECT_GT(kept.trajectory.duration(), free.trajectory.duration());
  EXPECT_LT(kept.trajectory.duration(), thesis.duration);
  expectWithinTheLimits(v, kept.trajectory, options.max_tilt);
  std::printf("rate margin 0 / 0.2 N s^2: T %.4f / %.4f s (thesis %.4f s), fastest roll/pitch %.2f / %.2f rad/s\n",
              free.trajectory.duration(), kept.trajectory.duration(), thesis.duration, w_free, w_kept);
}

// The largest excess over [F_min, F_max] of the command a first-order rotor lag tau needs to make a
// transfer's forces, F + tau dF/dt, on a 0.5 ms grid. dF/dt by one-sided differences of the flat map, the
// smaller excess of the two: where the forces step (the yaw acceleration does at the yaw spline's knots, by
// millinewtons) the command is an impulse, which only one of them sees.
// With `above`: how long the command is past a limit, summed over the rotors [s].
double commandExcess(const VehicleParams& v, const TransferTrajectory& t, double tau, double* above = nullptr) {
  double worst = -HUGE_VAL;
  if (above != nullptr) *above = 0.0;
  const double h = 1e-4, T = t.duration();
  for (double time = h; time <= T - h; time += 5e-4) {
    VehicleState before, now, after;
    EXPECT_EQ(flatToState(v, t.evaluate(time - h), &before), FlatMapStatus::kOk);
    EXPECT_EQ(flatToState(v, t.evaluate(time), &now), FlatMapStatus::kOk);
    EXPECT_EQ(flatToState(v, t.evaluate(time + h), &after), FlatMapStatus::kOk);
    for (int i = 0; i < 4; ++i) {
      const auto excess = [&](double rate) {
        const double command = now.rotor_forces[i] + tau * rate;
        return std::max(v.min_rotor_force - command, command - v.max_rotor_force);
      };
      const double e = std::min(excess((after.rotor_forces[i] - now.rotor_forces[i]) / h),
                                excess((now.rotor_forces[i] - before.rotor_forces[i]) / h));
      worst = std::max(worst, e);
      if (above != nullptr && e > 0.0) *above += 5e-4;
    }
  }
  return worst;
}

// Across the room as C^4 transfers with 6 + 3 points, our SQP and refined samples (the frontier's kind of
// shaping, small), and a motor lag of tau [s] (0: none).
ShapeOptions smallC4Options(double tau) {
  ShapeOptions o;
  o.time_budget = 60.0;  // (the evaluations decide, not the clock)
  o.extra_control_points = 6;
  o.extra_yaw_points = 3;
  o.continuity = TransferTrajectory::Continuity::kC4;
  o.samples_per_span = 4;
  o.solver = ShapeSolver::kSqp;
  o.refine_samples = true;
  o.motor_lag = tau;
  return o;
}

// ShapeOptions::motor_lag: the shaped C^4 transfer asks of the rotors' command what a first-order lag needs
// to make its forces, F + tau dF/dt, within the limits (within a little between the samples), where the
// forces' own limits let that command leave them by newtons (1.9 N here); still far shorter than the thesis'
// transfer.
TEST(ShapeOptimisation, AMotorLagKeepsTheCommandThatMakesTheForcesWithinTheLimits) {
  const VehicleParams v;
  const double tau = 0.02;
  ShapedAcross c4{acrossTheRoom(v), smallC4Options(0.0), ShapeResult()};  // both shaped as C^4 transfers
  const ShapeResult free = optimiseTransferShape(v, c4.room.a, c4.room.b, c4.room.thesis.trajectory, c4.options, 1e-3);
  ShapeOptions lagged_options = c4.options;
  lagged_options.motor_lag = tau;
  const ShapeResult lagged = optimiseTransferShape(v, c4.room.a, c4.room.b, c4.room.thesis.trajectory, lagged_options, 1e-3);
  ASSERT_TRUE(free.improved && lagged.improved) << free.message << " / " << lagged.message;
  const double excess_free = commandExcess(v, free.trajectory, tau);
  const double excess_lagged = commandExcess(v, lagged.trajectory, tau);
  EXPECT_GT(excess_free, 1.0) << "the forces' limits alone let the command leave [F_min, F_max]";
  // Up to what happens between the samples: the refinement looks on the dense check's 1 ms grid, and a
  // peak narrower than that (0.18 N for less than 1 ms here) is left.
  EXPECT_LT(excess_lagged, 0.25) << "the lag's rows keep it within, up to what happens between the samples";
  EXPECT_LT(lagged.trajectory.duration(), c4.room.thesis.duration);
  expectWithinTheLimits(v, lagged.trajectory, lagged_options.max_tilt);
  std::printf("motor lag 0 / %.0f ms: T %.4f / %.4f s (thesis %.4f s), command beyond the limits by %.3f / %.3f N\n",
              1e3 * tau, free.trajectory.duration(), lagged.trajectory.duration(), c4.room.thesis.duration,
              excess_free, excess_lagged);
}

// ShapeOptions::evaluation_threads: with the constraint samples split with a worker thread the shaping is
// the same to the last bit (each sample is evaluated alone, whichever thread evaluates it).
TEST(ShapeOptimisation, TwoEvaluationThreadsShapeTheSameTransfer) {
  const VehicleParams v;
  const AcrossTheRoom room = acrossTheRoom(v);
  const ShapeOptions one = smallC4Options(0.02);
  ShapeOptions two = one;
  two.evaluation_threads = 2;
  const ShapeResult a = optimiseTransferShape(v, room.a, room.b, room.thesis.trajectory, one, 1e-3);
  const ShapeResult b = optimiseTransferShape(v, room.a, room.b, room.thesis.trajectory, two, 1e-3);
  ASSERT_TRUE(a.improved) << a.message;
  EXPECT_EQ(a.trajectory.duration(), b.trajectory.duration());
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_TRUE(a.trajectory.interiorPoints() == b.trajectory.interiorPoints());
  EXPECT_TRUE(a.trajectory.interiorYaw() == b.trajectory.interiorYaw());
}

// A warm start, a transfer already in the asked space (a re-plan's departure from the flown one), from a
// shaped transfer's own answer: the shaping keeps it, within the limits and the command's, in a fraction of
// the evaluations the first shaping took. It is sampled at least 6 times a span, its near-active peaks become
// samples, and its rows near their limits start the first QP's active set (doc/optimality.md, "Faster warm
// re-plans").
TEST(ShapeOptimisation, AWarmStartFromAShapedTransferKeepsItInFewEvaluations) {
  const VehicleParams v;
  const double tau = 0.02;
  const AcrossTheRoom room = acrossTheRoom(v);
  const ShapeOptions options = smallC4Options(tau);
  const ShapeResult first = optimiseTransferShape(v, room.a, room.b, room.thesis.trajectory, options, 1e-3);
  ASSERT_TRUE(first.improved) << first.message;
  const ShapeResult again = optimiseTransferShape(v, room.a, room.b, first.trajectory, options, 1e-3);
  const double T = first.trajectory.duration(), T_again = again.trajectory.duration();
  EXPECT_NEAR(T_again, T, 2e-3 * T);
  EXPECT_LT(again.iterations, first.iterations / 3) << again.message;
  expectWithinTheLimits(v, again.trajectory, options.max_tilt);
  double above_first = 0.0, above_again = 0.0;
  const double excess_first = commandExcess(v, first.trajectory, tau, &above_first);
  const double excess_again = commandExcess(v, again.trajectory, tau, &above_again);
  // Between the samples the command rides past the limits, as the lag's rows allow: 0.18 N at most for the
  // first, 0.85 N for the warm one, whose samples sit elsewhere, against the 2.3 N the forces' limits alone
  // allow. (The refinement looks at the forces; where the warm answer's command peaks between its samples
  // nothing makes them samples. In flight: doc/optimality.md, "Faster warm re-plans".)
  EXPECT_LT(excess_again, 1.0);
  std::printf("across the room, 6 + 3 C^4 points with the lag: %.4f s in %d evaluations (command beyond by %.3f N, %.1f rotor-ms), warm from there %.4f s in %d (%.3f N, %.1f rotor-ms)\n",
              T, first.iterations, excess_first, 1e3 * above_first, T_again, again.iterations, excess_again, 1e3 * above_again);
}

// An SLSQP round may stop within the rotor limits (the dense check passes) but outside its own rows, the
// margins' room: such an answer is not taken, the next round goes on from it. Rounds of a few evaluations
// stop early on purpose here; whatever comes out holds the rate margin at every sample (taken as it came,
// the 7-evaluation answer left 34 mN less than the margin asks).
TEST(ShapeOptimisation, AnAnswerOutsideTheMarginsRoomIsNotTaken) {
  const VehicleParams v;
  int misses = 0, improved = 0;
  for (int evaluations : {3, 4, 5, 6, 7}) {
    const ShapedTwice s = shapeAcrossTheRoomTwice(v, 4, 4, [&](ShapeOptions* o) {
      o->rate_margin = 0.2;
      o->max_iterations = evaluations;
    });
    misses += s.tweaked.margin_misses;
    if (!s.tweaked.improved) continue;
    ++improved;
    double fastest = 0.0;
    EXPECT_GE(spareBeyondTheRateMargin(v, s.tweaked.trajectory, s.options, &fastest), -1e-3)
        << evaluations << " evaluations per round: " << s.tweaked.message;
    expectWithinTheLimits(v, s.tweaked.trajectory, s.options.max_tilt);
  }
  EXPECT_GT(misses, 0) << "no round stopped outside the rows: the check was not exercised";
  EXPECT_GT(improved, 0);
}

// ShapeOptions::continuation: the levels the points are placed through (16 -> 8 -> 4 -> 2 by halves,
// 16 -> 10 -> 6 -> 4 -> 2 by 2/3). Across the room both paths place all 16 + 8 points and more than halve
// the thesis' transfer (1.646 s by halves, 1.650 s by 2/3; with the Jacobian's snap columns by finite
// differences, halves stopped at the 8 + 4 answer, 1.828 s, and 2/3 gave 1.652 s). Either answer passes the
// independent dense check; the default is the halving the planner always had.
TEST(ShapeOptimisation, SmallerContinuationStepsPlaceManyPointsAndEveryAnswerKeepsTheLimits) {
  const VehicleParams v;
  const ShapedTwice s = shapeAcrossTheRoomTwice(v, 16, 8, [](ShapeOptions* o) { o->continuation = 2.0 / 3.0; });
  const ShapeResult &halves = s.result, &thirds = s.tweaked;
  EXPECT_EQ(ShapeOptions().continuation, 0.5);
  ASSERT_TRUE(halves.improved && thirds.improved);
  for (const ShapeResult* r : {&halves, &thirds}) {
    EXPECT_LT(r->trajectory.duration(), s.room.thesis.duration);
    expectWithinTheLimits(v, r->trajectory, s.options.max_tilt);
  }
  // Each path ends with all 16 + 8 points placed (by halves it used to end at its 8 + 4 level's answer,
  // before the Jacobian's snap columns were in closed form) and under half the thesis' duration; the
  // steps differ, and so does the work.
  for (const ShapeResult* r : {&halves, &thirds}) {
    EXPECT_EQ(r->trajectory.interiorPoints().rows(), 16);
    EXPECT_EQ(r->trajectory.interiorYaw().rows(), 8);
    EXPECT_LT(r->trajectory.duration(), 0.5 * s.room.thesis.duration);
  }
  EXPECT_NE(halves.iterations, thirds.iterations);
  std::printf("16 + 8 points across the room: %.4f s by halves (%d evaluations), %.4f s by 2/3 (%d); thesis %.4f s\n",
              halves.trajectory.duration(), halves.iterations, thirds.trajectory.duration(), thirds.iterations,
              s.room.thesis.duration);
}

// ShapeOptions::refine_samples: an answer that breaks the limits between the samples gets those instants
// as samples and is solved again, instead of every constraint being backed off by twice the violation.
// The transfer then passes the independent check closer to the limits it keeps, and is shorter.
TEST(ShapeOptimisation, InstantsBetweenTheSamplesBecomeSamplesInsteadOfABackOff) {
  const VehicleParams v;
  for (int k : {4, 8}) {
    const ShapedTwice s = shapeAcrossTheRoomTwice(v, k, 4, [](ShapeOptions* o) { o->refine_samples = true; });
    const ShapeResult &backed_off = s.result, &refined = s.tweaked;
    ASSERT_TRUE(backed_off.improved && refined.improved);
    expectWithinTheLimits(v, refined.trajectory, s.options.max_tilt);
    const RotorViolation a = denseTransferViolation(v, backed_off.trajectory, 5e-4);
    const RotorViolation b = denseTransferViolation(v, refined.trajectory, 5e-4);
    // The room left at the nearer limit at the worst instant [N]: the back-off leaves more than it needs.
    EXPECT_LT(-b.value, -a.value) << k << " points";
    EXPECT_LT(refined.trajectory.duration(), backed_off.trajectory.duration()) << k << " points";
    std::printf("%d + 4 points across the room: %.4f s backed off (%.3f N of room left), %.4f s refined (%.3f N)\n",
                k, backed_off.trajectory.duration(), -a.value, refined.trajectory.duration(), -b.value);
  }
}

// ShapeOptions::solver kSqp: the planner's own SQP (sqp.h) places the points instead of NLopt's SLSQP.
// Across the room, with refined samples, its transfers pass the independent check, keep the boundary
// data, and are as short as SLSQP's or shorter (planning time is the benchmarks' business).
TEST(ShapeOptimisation, OurOwnSqpPlacesThePointsAtLeastAsWellAsSlsqpWithinTheLimits) {
  const VehicleParams v;
  for (const auto& [k, j] : {std::pair<int, int>{4, 4}, std::pair<int, int>{10, 5}}) {
    const ShapedTwice s = shapeAcrossTheRoomTwice(v, k, j, [](ShapeOptions* o) { o->solver = ShapeSolver::kSqp; });
    ShapeOptions refined = s.options;  // (the tweaked options: the SQP's)
    refined.refine_samples = true;
    refined.solver = ShapeSolver::kSlsqp;
    const ShapeResult slsqp = optimiseTransferShape(v, s.room.a, s.room.b, s.room.thesis.trajectory, refined, 1e-3);
    refined.solver = ShapeSolver::kSqp;
    const ShapeResult sqp = optimiseTransferShape(v, s.room.a, s.room.b, s.room.thesis.trajectory, refined, 1e-3);
    ASSERT_TRUE(slsqp.improved && sqp.improved) << sqp.message;
    for (const ShapeResult* r : {&s.tweaked, &sqp}) {
      expectWithinTheLimits(v, r->trajectory, s.options.max_tilt);
      expectBoundary(r->trajectory.evaluate(0.0), s.room.a, 1e-9);
      expectBoundary(r->trajectory.evaluate(r->trajectory.duration()), s.room.b, 1e-8);
      EXPECT_EQ(r->trajectory.interiorPoints().rows(), k);
    }
    // Backed off globally (not refined: no configuration flies that with the SQP) each solver ends in a
    // local optimum of its own, 10 + 5 2.2 % apart since the SQP stops on the QP's predicted gain (1.9 %
    // before); refined, as the launch files and benchmarks shape, the two agree to 0.02 %.
    EXPECT_LT(s.tweaked.trajectory.duration(), 1.03 * s.result.trajectory.duration()) << k << " + " << j;
    EXPECT_LT(sqp.trajectory.duration(), 1.005 * slsqp.trajectory.duration()) << k << " + " << j << " refined";
    std::printf("%d + %d points across the room: SLSQP %.4f s (%d evaluations), SQP %.4f s (%d); refined %.4f s "
                "(%d), %.4f s (%d)\n",
                k, j, s.result.trajectory.duration(), s.result.iterations, s.tweaked.trajectory.duration(),
                s.tweaked.iterations, slsqp.trajectory.duration(), slsqp.iterations, sqp.trajectory.duration(),
                sqp.iterations);
  }
}

TEST(ShapeOptimisation, ThePlannerFliesTheShorterTransfersThroughItsDenseCheck) {
  const VehicleParams v;
  const PlanRequest req = testing::thesisRequest(1.0, "local");
  const PlanResult thesis = GraspPlanner(v).plan(req);
  PlannerOptions options;
  options.shape.extra_control_points = 4;
  const PlanResult shaped = GraspPlanner(v, options).plan(req);
  ASSERT_TRUE(thesis.success) << thesis.message;
  ASSERT_TRUE(shaped.success) << shaped.message;
  EXPECT_NEAR(shaped.grasp_duration, thesis.grasp_duration, 1e-12) << "the same closure";
  EXPECT_LT(shaped.totalDuration(), thesis.totalDuration() - 0.2);
  EXPECT_LE(shaped.max_violation, 1e-6);
  // The published samples follow the shaped transfers.
  ASSERT_FALSE(shaped.samples.empty());
  EXPECT_NEAR(shaped.samples.back().time, shaped.totalDuration(), 1e-9);
  EXPECT_LT((shaped.samples.back().state.position - req.final.position).norm(), 1e-6);
}

}  // namespace
}  // namespace quad_grasp_planner

namespace quad_grasp_planner {
namespace {

using testing::section66Closure;
using testing::section66Request;

// Section 6.6: from hover at (0, -10, 2) to the zeta_g = 0 horizontal closure, no duration of the thesis'
// transfer keeps the rotor limits (its figures 6.6-6.9); with extra control points the approach exists.
TEST(ShapeOptimisation, TheSection66ExampleIsPlannedWithExtraControlPoints) {
  const VehicleParams v;
  const PlanRequest req = section66Request();
  const PlanResult thesis = GraspPlanner(v).plan(req);
  EXPECT_FALSE(thesis.success) << "the thesis' space has no feasible approach here";
  PlannerOptions options;
  options.shape.extra_control_points = 12;
  options.shape.time_budget = 60.0;  // the evaluation limits decide, not the clock
  const PlanResult shaped = GraspPlanner(v, options).plan(req);
  ASSERT_TRUE(shaped.success) << shaped.message;
  EXPECT_LE(shaped.max_violation, 1e-6);
  EXPECT_NEAR(shaped.closure.xi, 0.4, 1e-12);
  // The gripper is on the target when the closure starts.
  EXPECT_LT((shaped.samples.front().state.position - req.initial.position).norm(), 1e-9);
  VehicleState at_grasp;
  ASSERT_EQ(flatToState(v, shaped.grasp_start, &at_grasp), FlatMapStatus::kOk);
  EXPECT_LT((at_grasp.position + at_grasp.R_W_B * v.gripperOffsetBody() - req.target_position).norm(), 1e-6);
  // Its grasp start is the circle's (TheSection66GraspStartIsTheCircleStateInClosedForm).
  ClosureTrajectory circle;
  ASSERT_EQ(circle.create(v, shaped.closure, req.target_position, Eigen::Vector3d::Zero()), "");
  EXPECT_LT((shaped.grasp_start.position - circle.evaluate(0.0).position).norm(), 1e-9);
  EXPECT_LT((shaped.grasp_start.velocity - circle.evaluate(0.0).velocity).norm(), 1e-9);
  EXPECT_LT((shaped.grasp_start.acceleration - circle.evaluate(0.0).acceleration).norm(), 1e-9);
  EXPECT_LT((shaped.grasp_start.jerk - circle.evaluate(0.0).jerk).norm(), 1e-9);
}

// The section 6.6 grasp-start flat state (the thesis withholds its numbers as an acceptance check; the
// README prints ours), derived here without the closure class: the body sits at -R_R_B B_r_G from the target
// with R_R_B = Ry(xi_g + beta - pi) Rz(pi - alpha) (zeta_g = 0) and circles it at
// Omega = sqrt(-g tan(xi_g + beta) / (rho sin xi_g)), so its derivatives are Omega e_z x the previous
// one and the heading turns at Omega. Physics the closure must also meet: the thrust direction of that
// attitude is that of a + g e_z, and the gripper is on the target.
TEST(ShapeOptimisation, TheSection66GraspStartIsTheCircleStateInClosedForm) {
  const VehicleParams v;
  const ClosureParams p = section66Closure();
  ClosureTrajectory circle;
  ASSERT_EQ(circle.create(v, p, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()), "");
  const FlatOutput f = circle.evaluate(0.0);
  const double a = v.gripper_azimuth, b = v.gripper_zenith, rho = v.gripper_radius, g = v.gravity;
  const Eigen::Vector3d gripper_body = rho * Eigen::Vector3d(std::sin(b) * std::cos(a), std::sin(b) * std::sin(a), std::cos(b));
  const Eigen::Matrix3d R = Eigen::AngleAxisd(p.xi + b - M_PI, Eigen::Vector3d::UnitY()).toRotationMatrix() *
                            Eigen::AngleAxisd(M_PI - a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const double omega = std::sqrt(-g * std::tan(p.xi + b) / (rho * std::sin(p.xi)));
  const Eigen::Vector3d w(0, 0, omega);
  const Eigen::Vector3d r = -R * gripper_body, vel = w.cross(r), acc = w.cross(vel), jerk = w.cross(acc);
  EXPECT_LT((f.position - r).norm(), 1e-12);
  EXPECT_LT((f.velocity - vel).norm(), 1e-12);
  EXPECT_LT((f.acceleration - acc).norm(), 1e-12);
  EXPECT_LT((f.jerk - jerk).norm(), 1e-12);
  EXPECT_NEAR(wrapToPi(f.yaw - std::atan2(R(1, 0), R(0, 0))), 0.0, 1e-12);
  EXPECT_NEAR(f.yaw_rate, omega, 1e-12);
  EXPECT_LT((acc + g * Eigen::Vector3d::UnitZ()).normalized().cross(R.col(2)).norm(), 1e-12) << "thrust along z_B";
  EXPECT_LT((r + R * gripper_body).norm(), 1e-12) << "the gripper on the target";
  EXPECT_GT(omega, 0.0);
}

// With the launch files' 1 N planning margin too: the shape optimisation restores the approach from the
// least-violating duration of the thesis' space (the search's own start, that of its smallest coarse check
// at T = 30 s and 19 N beyond the limits, restored nothing), and a failure names the limits it measured.
TEST(ShapeOptimisation, TheSection66ExampleIsPlannedWithinTheLaunchFilesMargin) {
  const VehicleParams v;
  const PlanRequest req = section66Request();
  PlannerOptions options;
  options.rotor_force_margin = 1.0;
  options.shape.extra_control_points = 12;
  options.shape.time_budget = 60.0;  // the evaluation limits decide, not the clock
  const PlanResult shaped = GraspPlanner(v, options).plan(req);
  ASSERT_TRUE(shaped.success) << shaped.message;
  for (const TransferTrajectory* t : {&shaped.approach, &shaped.depart}) {
    const RotorViolation dense = denseTransferViolation(v, *t, 1e-3);
    EXPECT_GE(dense.min_force, v.min_rotor_force + 1.0 - 1e-6);
    EXPECT_LE(dense.max_force, v.max_rotor_force - 1.0 + 1e-6);
  }
  options.shape.extra_control_points = 0;
  const PlanResult thesis = GraspPlanner(v, options).plan(req);
  ASSERT_FALSE(thesis.success);
  EXPECT_NE(thesis.message.find("the vehicle's [0, 10] N less the 1 N planning margin"), std::string::npos)
      << thesis.message;
}

// The same with the launch files' solver (our SQP, refined samples), which restores an infeasible start
// with its own minimax: planned for every number of points from 8 to 16, every transfer within the
// margin at the 1 ms check. (SLSQP's restoration ends outside in most of its calls there, and whether a
// later round gets in turned on the rounding of the Jacobian: doc/optimality.md.)
TEST(ShapeOptimisation, TheSection66ExampleIsPlannedWithinTheMarginByTheSqpForEveryNumberOfPoints) {
  const VehicleParams v;
  const PlanRequest req = section66Request();
  for (int extra : {8, 12, 16}) {
    PlannerOptions options;
    options.rotor_force_margin = 1.0;
    options.shape.extra_control_points = extra;
    options.shape.solver = ShapeSolver::kSqp;
    options.shape.refine_samples = true;
    options.shape.time_budget = 60.0;  // the iteration limits decide, not the clock
    const PlanResult shaped = GraspPlanner(v, options).plan(req);
    ASSERT_TRUE(shaped.success) << extra << " points: " << shaped.message;
    for (const TransferTrajectory* t : {&shaped.approach, &shaped.depart}) {
      const RotorViolation dense = denseTransferViolation(v, *t, 1e-3);
      EXPECT_GE(dense.min_force, v.min_rotor_force + 1.0 - 1e-6) << extra << " points";
      EXPECT_LE(dense.max_force, v.max_rotor_force - 1.0 + 1e-6) << extra << " points";
    }
  }
}

// And a transfer between two points of that closure circle (from its end back to its grasp point,
// MODE_TRANSFER): with the nearest yaw turn no duration of the thesis' space keeps the limits (3.6 N beyond
// them at best), and the shape optimisation restores one with 16 extra points (11.6 s). With the yaw turned
// the other way round the thesis' space flies it in 1.76 s, and the planner chooses that winding.
TEST(ShapeOptimisation, ATransferBetweenTwoPointsOfTheSection66CircleIsPlannedWithExtraControlPoints) {
  const VehicleParams v;
  PlanRequest req = testing::section66CircleTransfer(v);
  PlannerOptions options;
  options.shape.time_budget = 60.0;  // the evaluation limits decide, not the clock
  req.extra_control_points = -1;
  PlannerOptions nearest = options;  // the thesis' search keeps the nearest yaw turn
  nearest.thesis_reference = true;
  const PlanResult thesis = GraspPlanner(v, nearest).plan(req);
  EXPECT_FALSE(thesis.success);
  EXPECT_NE(thesis.message.find("no feasible transfer"), std::string::npos) << thesis.message;
  // The yaw turned the other way round: the thesis' own space flies it.
  const PlanResult wound = GraspPlanner(v, options).plan(req);
  ASSERT_TRUE(wound.success) << wound.message;
  EXPECT_NE(wound.message.find("took another winding of the yaw"), std::string::npos) << wound.message;
  EXPECT_LT(wound.depart_duration, 2.0);
  EXPECT_LE(wound.max_violation, 1e-6);
  expectBoundary(wound.depart.evaluate(0.0), req.initial, 1e-8);
  EXPECT_NEAR(wrapToPi(wound.depart.evaluate(wound.depart_duration).yaw - req.final.yaw), 0.0, 1e-8);
  EXPECT_GT(std::abs(wound.depart.evaluate(wound.depart_duration).yaw - req.initial.yaw), M_PI);
  req.extra_control_points = 16;
  const PlanResult shaped = GraspPlanner(v, options).plan(req);
  ASSERT_TRUE(shaped.success) << shaped.message;
  EXPECT_LE(shaped.max_violation, 1e-6);
  expectBoundary(shaped.depart.evaluate(0.0), req.initial, 1e-8);
  FlatBoundary end = req.final;  // modulo the winding
  end.yaw = unwrapNear(end.yaw, shaped.depart.evaluate(shaped.depart_duration).yaw);
  expectBoundary(shaped.depart.evaluate(shaped.depart_duration), end, 1e-8);
  EXPECT_LE(shaped.depart_duration, wound.depart_duration + 1e-9) << "the shape starts from the wound transfer";
}

}  // namespace
}  // namespace quad_grasp_planner

namespace quad_grasp_planner {
namespace {

// The planning margin is not physics: a boundary state inside its band is planned with the margin it
// leaves, and only the vehicle's own limits refuse one.
TEST(PlanningMargin, IsRelaxedWhereTheRequestsBoundaryNeedsItAndTheMessagesSayWhichLimit) {
  const VehicleParams v;
  PlannerOptions options;
  options.rotor_force_margin = 1.0;
  const GraspPlanner planner(v, options);
  PlanRequest req = testing::thesisRequest(0.0, "local");
  const PlanResult usual = planner.plan(req);
  ASSERT_TRUE(usual.success) << usual.message;
  EXPECT_DOUBLE_EQ(usual.rotor_force_margin, 1.0);
  // Falling at 7 m/s^2: each rotor gives m (g - 7) / 4 = 0.53 N, inside the 1 N band.
  req.initial.acceleration = Eigen::Vector3d(0, 0, -7.0);
  const double needed = v.mass * (v.gravity - 7.0) / 4.0;
  EXPECT_NEAR(planner.marginFor(req), 0.5 * needed, 1e-9) << "half of what the boundary leaves";
  const PlanResult relaxed = planner.plan(req);
  ASSERT_TRUE(relaxed.success) << relaxed.message;
  EXPECT_NEAR(relaxed.rotor_force_margin, 0.5 * needed, 1e-9);
  EXPECT_NE(relaxed.message.find("planning margin"), std::string::npos) << relaxed.message;
  EXPECT_LE(relaxed.max_violation, 1e-6);
  // Climbing at 45 m/s^2 needs 10.3 N a rotor: the vehicle's limits refuse it, and say so.
  req.initial.acceleration = Eigen::Vector3d(0, 0, 45.0);
  const PlanResult refused = planner.plan(req);
  EXPECT_FALSE(refused.success);
  EXPECT_NE(refused.message.find("outside the vehicle's limits [0, 10] N"), std::string::npos) << refused.message;
}

}  // namespace
}  // namespace quad_grasp_planner
