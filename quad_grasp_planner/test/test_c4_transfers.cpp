// C^4 transfers (TransferTrajectory::Continuity::kC4): degree 5 for the position and 3 for the yaw keep
// snap and yaw acceleration at both ends and continuous across every knot, so the planned rotor forces
// have no steps: not at the knots, and not where a transfer meets the closure.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "quad_grasp_planner/closure.h"
#include "quad_grasp_planner/grasp_planner.h"
#include "quad_grasp_planner/min_time_transfer.h"
#include "quad_grasp_planner/shape_optimisation.h"
#include "test_utils.h"

namespace quad_grasp_planner {
namespace {

using Continuity = TransferTrajectory::Continuity;

FlatBoundary movingState(testing::Random& rng) { return testing::movingBoundary(rng, true); }

// Every derivative the boundary fixes, to a tolerance relative to its size.
void expectBoundary(const FlatOutput& f, const FlatBoundary& b, double tolerance) {
  const auto near = [&](const Eigen::Vector3d& x, const Eigen::Vector3d& y) {
    return (x - y).norm() <= tolerance * std::max(1.0, y.norm());
  };
  EXPECT_TRUE(near(f.position, b.position));
  EXPECT_TRUE(near(f.velocity, b.velocity));
  EXPECT_TRUE(near(f.acceleration, b.acceleration));
  EXPECT_TRUE(near(f.jerk, b.jerk));
  EXPECT_TRUE(near(f.snap, b.snap)) << f.snap.transpose() << " vs " << b.snap.transpose();
  EXPECT_NEAR(f.yaw, b.yaw, tolerance);
  EXPECT_NEAR(f.yaw_rate, b.yaw_rate, tolerance);
  EXPECT_NEAR(f.yaw_acceleration, b.yaw_acceleration, tolerance * std::max(1.0, std::abs(b.yaw_acceleration)));
}

TEST(C4Transfers, KeepSnapAndYawAccelerationAtBothEndsAndAreC4AcrossEveryKnot) {
  testing::Random rng(23);
  const FlatBoundary a = movingState(rng), b = movingState(rng);
  for (int extra : {0, 3, 12}) {
    for (bool free_knots : {false, true}) {
      TransferTrajectory::InteriorPoints interior(extra, 3);
      for (int i = 0; i < extra; ++i) interior.row(i) = rng.vector(4.0).transpose();
      TransferTrajectory::InteriorYaw yaw(extra / 3);
      for (int i = 0; i < yaw.rows(); ++i) yaw(i) = rng.uniform(-3, 3);
      std::vector<double> widths;
      if (free_knots) {
        for (int k = 0; k < 5 + extra; ++k) widths.push_back(rng.uniform(0.2, 2.0));
      }
      TransferTrajectory t;
      std::string why;
      ASSERT_TRUE(t.create(a, b, 2.5, interior, yaw, widths, Continuity::kC4, &why)) << why;
      EXPECT_EQ(t.continuity(), Continuity::kC4);
      EXPECT_EQ(t.spans(), 5 + extra);
      EXPECT_EQ(t.yawSpans(), 3 + yaw.rows());
      expectBoundary(t.evaluate(0.0), a, 1e-8);
      expectBoundary(t.evaluate(2.5), b, 1e-7);
      // Snap (hence the forces) continuous at every position knot, yaw acceleration at every yaw knot.
      for (double knot : t.interiorKnotTimes()) {
        const FlatOutput l = t.evaluate(knot - 1e-9), r = t.evaluate(knot + 1e-9);
        EXPECT_LT((l.snap - r.snap).norm(), 1e-3 * std::max(1.0, l.snap.norm())) << "at " << knot;
      }
      for (int k = 1; k < t.yawSpans(); ++k) {
        const double knot = 2.5 * k / t.yawSpans();
        EXPECT_NEAR(t.evaluate(knot - 1e-9).yaw_acceleration, t.evaluate(knot + 1e-9).yaw_acceleration, 1e-4);
      }
      // Each derivative is the derivative of the one before, and the position is the degree-5 B-spline.
      const double h = 1e-5;
      for (double time : {0.4, 1.3, 2.1}) {
        const FlatOutput p = t.evaluate(time + h), m = t.evaluate(time - h), f = t.evaluate(time);
        EXPECT_LT(((p.jerk - m.jerk) / (2 * h) - f.snap).norm(), 1e-4 * std::max(1.0, f.snap.norm()));
        EXPECT_LT(((p.position - m.position) / (2 * h) - f.velocity).norm(), 1e-6);
        EXPECT_NEAR((p.yaw_rate - m.yaw_rate) / (2 * h), f.yaw_acceleration, 1e-5);
      }
      const BSpline spline = t.positionSpline();
      for (double time : {0.05, 1.7}) {
        const Eigen::MatrixXd d = spline.evaluate(time, 4);
        EXPECT_LT((d.row(0).transpose() - t.evaluate(time).position).norm(), 1e-8);
        EXPECT_LT((d.row(4).transpose() - t.evaluate(time).snap).norm(), 1e-4 * std::max(1.0, t.evaluate(time).snap.norm()));
      }
    }
  }
  TransferTrajectory bad;
  std::string why;
  EXPECT_FALSE(bad.create(a, b, 2.0, TransferTrajectory::InteriorPoints(), TransferTrajectory::InteriorYaw(),
                          {1.0, 1.0, 1.0, 1.0}, Continuity::kC4, &why));
  EXPECT_NE(why.find("5 + the extra points"), std::string::npos) << why;
}

// The thesis' transfers ignore the boundary's snap, as before: a C^3 transfer is the same with or without it.
TEST(C4Transfers, TheThesisTransferIgnoresTheBoundarySnap) {
  testing::Random rng(29);
  FlatBoundary a = movingState(rng), b = movingState(rng);
  TransferTrajectory with, without;
  ASSERT_TRUE(with.create(a, b, 2.0));
  a.snap.setZero();
  b.snap.setZero();
  a.yaw_acceleration = b.yaw_acceleration = 0.0;
  ASSERT_TRUE(without.create(a, b, 2.0));
  for (double time : {0.0, 0.7, 2.0}) {
    EXPECT_EQ(with.evaluate(time).snap, without.evaluate(time).snap);
    EXPECT_EQ(with.evaluate(time).yaw_acceleration, without.evaluate(time).yaw_acceleration);
  }
  EXPECT_EQ(with.continuity(), Continuity::kC3);
}

// The largest change of any rotor force between samples dt apart over the whole plan [N].
double largestForceStep(const VehicleParams& v, const PlanResult& plan, double dt) {
  double worst = 0.0;
  Eigen::Vector4d previous = plan.evaluate(v, 0.0).state.rotor_forces;
  for (double t = dt; t <= plan.totalDuration(); t += dt) {
    const Eigen::Vector4d forces = plan.evaluate(v, t).state.rotor_forces;
    worst = std::max(worst, (forces - previous).cwiseAbs().maxCoeff());
    previous = forces;
  }
  return worst;
}

// Planned with C^4 transfers (with and without extra points), the plan is still within the limits and
// its rotor forces are continuous: over 10 us they move by less than 5 mN anywhere (500 N/s; the
// fastest shaped transfer's forces change by about 200 N/s), where the thesis' transfers step by a
// tenth of a newton or more at their knots and at the closure's ends.
TEST(C4Transfers, ThePlannedRotorForcesHaveNoSteps) {
  const VehicleParams v;
  const PlanRequest req = testing::thesisRequest(1.0, "fixed");
  const PlanResult thesis = GraspPlanner(v).plan(req);
  ASSERT_TRUE(thesis.success) << thesis.message;
  const double dt = 1e-5;
  const double thesis_step = largestForceStep(v, thesis, dt);
  EXPECT_GT(thesis_step, 0.1) << "the thesis' transfers step their forces";
  for (int extra : {0, 4}) {
    PlannerOptions options;
    options.shape.continuity = Continuity::kC4;
    options.shape.extra_control_points = extra;
    options.shape.extra_yaw_points = extra;
    const PlanResult smooth = GraspPlanner(v, options).plan(req);
    ASSERT_TRUE(smooth.success) << smooth.message;
    EXPECT_EQ(smooth.approach.continuity(), Continuity::kC4) << extra << " extra points";
    EXPECT_EQ(smooth.depart.continuity(), Continuity::kC4) << extra << " extra points";
    EXPECT_LE(smooth.max_violation, 1e-6);
    EXPECT_NEAR(smooth.grasp_duration, thesis.grasp_duration, 1e-12) << "the same closure";
    const double step = largestForceStep(v, smooth, dt);
    std::printf("largest rotor-force change over 10 us: %.4f N (C^4, %d extra points), %.4f N (the thesis' transfers)\n",
                step, extra, thesis_step);
    EXPECT_LT(step, 5e-3) << extra << " extra points; the thesis' plan steps by " << thesis_step << " N";
    // The junctions with the closure match in snap and yaw acceleration.
    const FlatOutput end_of_approach = smooth.approach.evaluate(smooth.approach_duration);
    EXPECT_LT((end_of_approach.snap - smooth.grasp_start.snap).norm(), 1e-6 * std::max(1.0, smooth.grasp_start.snap.norm()));
    EXPECT_NEAR(end_of_approach.yaw_acceleration, smooth.grasp_start.yaw_acceleration, 1e-6);
    const FlatOutput start_of_depart = smooth.depart.evaluate(0.0);
    EXPECT_LT((start_of_depart.snap - smooth.grasp_end.snap).norm(), 1e-6 * std::max(1.0, smooth.grasp_end.snap.norm()));
  }
}

// Three of the frontier configuration's settings (README, "Optimality"): the closure searched with the
// thesis' C^3 transfers and the shaping making them C^4 (search_c3_transfers), a continuation that stops
// at five points (coarsest_points), three samples per span. Its plan is C^4 end to end, steps no force,
// keeps the limits, and is about as short as the C^4 search's (the same to the millisecond here).
TEST(C4Transfers, SearchedInTheThesisSpaceAndShapedC4AsShortAsTheC4Search) {
  const VehicleParams v;
  const PlanRequest req = testing::thesisRequest(1.0, "fixed");
  PlannerOptions options;
  options.shape.continuity = Continuity::kC4;
  options.shape.extra_control_points = 10;
  options.shape.extra_yaw_points = 5;
  options.shape.refine_samples = true;
  options.shape.solver = ShapeSolver::kSqp;
  const PlanResult c4_search = GraspPlanner(v, options).plan(req);
  options.search_c3_transfers = true;
  options.shape.coarsest_points = 5;
  options.shape.samples_per_span = 3;
  const PlanResult c3_search = GraspPlanner(v, options).plan(req);
  ASSERT_TRUE(c4_search.success) << c4_search.message;
  ASSERT_TRUE(c3_search.success) << c3_search.message;
  EXPECT_EQ(c3_search.approach.continuity(), Continuity::kC4);
  EXPECT_EQ(c3_search.depart.continuity(), Continuity::kC4);
  EXPECT_LE(c3_search.max_violation, 1e-6);
  // (over 10 us: the fast shaped transfer's forces change by up to some 800 N/s; a C^3 knot steps by
  // tenths of a newton)
  EXPECT_LT(largestForceStep(v, c3_search, 1e-5), 0.02) << "no step of the planned forces";
  EXPECT_LT(c3_search.totalDuration(), 1.03 * c4_search.totalDuration());
  std::printf("10 + 5 points, C^4: %.3f s searched with C^4 transfers, %.3f s with the thesis' and shaped C^4\n",
              c4_search.totalDuration(), c3_search.totalDuration());
}

}  // namespace
}  // namespace quad_grasp_planner

namespace quad_grasp_planner {
namespace {

// Made C^4 by the shape optimisation, a thesis transfer keeps its boundary data, snap included, and the
// limits; where the C^4 search finds no plan the planner falls back to the thesis' transfers and says so.
TEST(C4Transfers, TheShapeOptimisationMakesAThesisTransferC4) {
  const VehicleParams v;
  FlatBoundary a, b;
  a.position = Eigen::Vector3d(0, 4, 3);
  b.position = Eigen::Vector3d(0, -4, 3);
  b.velocity = Eigen::Vector3d(0, -1, 0);
  b.acceleration = Eigen::Vector3d(0.5, 0, 0);
  b.snap = Eigen::Vector3d(0, 3, -1);
  b.yaw = 0.5;
  const MinTimeTransferResult thesis = minTimeTransfer(v, a, b, MinTimeTransferOptions());
  ASSERT_TRUE(thesis.feasible) << thesis.message;
  ShapeOptions options;
  options.continuity = TransferTrajectory::Continuity::kC4;
  const ShapeResult r = optimiseTransferShape(v, a, b, thesis.trajectory, options, 1e-3);
  ASSERT_TRUE(r.improved) << r.message;
  EXPECT_EQ(r.trajectory.continuity(), TransferTrajectory::Continuity::kC4);
  EXPECT_LE(r.violation, 0.0);
  expectBoundary(r.trajectory.evaluate(0.0), a, 1e-8);
  expectBoundary(r.trajectory.evaluate(r.trajectory.duration()), b, 1e-7);
}

// A transfer between two points of section 6.6's circle (MODE_TRANSFER, as in test_shape_optimisation):
// C^4 flies it too, with the other yaw winding. Section 6.6's own example has no approach in either
// space: the C^4 search fails, the planner tries the thesis' transfers, and the message says both.
TEST(C4Transfers, PlanTheSection66CircleTransferAndFallBackToTheThesisTransfersWhereTheyFindNone) {
  const VehicleParams v;
  const PlanRequest req = testing::section66CircleTransfer(v);
  PlannerOptions options;
  options.shape.continuity = Continuity::kC4;
  const PlanResult transfer = GraspPlanner(v, options).plan(req);
  ASSERT_TRUE(transfer.success) << transfer.message;
  EXPECT_EQ(transfer.depart.continuity(), Continuity::kC4);
  EXPECT_LE(transfer.max_violation, 1e-6);
  EXPECT_LT(transfer.depart_duration, 2.0);
  expectBoundary(transfer.depart.evaluate(0.0), req.initial, 1e-7);

  const PlanRequest example = testing::section66Request();
  const PlanResult none = GraspPlanner(v, options).plan(example);
  EXPECT_FALSE(none.success);
  EXPECT_NE(none.message.find("with the thesis' C^3 transfers: no C^4 plan ("), std::string::npos) << none.message;
}

}  // namespace
}  // namespace quad_grasp_planner
