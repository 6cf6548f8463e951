// Transfer trajectories between two sets of flat boundary conditions (thesis section 6.5, eq.
// 6.20/6.21): a clamped degree-4 B-spline with 8 control points for the position (position,
// velocity, acceleration and jerk at both ends: C^3) and a degree-2 B-spline with 4 control points
// for the yaw (yaw and yaw rate at both ends: C^1). There the duration T is the only free variable.
// A transfer may also carry k extra interior control points of the position (8 + k in all, uniform
// knots; the boundary data still fixes the first and last four) and j of the yaw (4 + j, the first and
// last two fixed): the larger search space of shape_optimisation.h, where the points are placed by the
// optimiser.
//
// C^4 transfers (Continuity::kC4, not the thesis') are one degree smoother: degree 5 with 10 + k control
// points for the position (snap at both ends as well: the first and last five fixed) and degree 3 with
// 6 + j for the yaw (yaw acceleration too: three each end). Snap and yaw acceleration, hence the
// angular acceleration and the rotor forces, are then continuous: no steps at the knots or at the
// junctions with the closure.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "quad_grasp_planner/bspline.h"
#include "quad_grasp_planner/flat_map.h"

namespace quad_grasp_planner {

// Flat boundary conditions of a transfer (the FlatState message): world frame.
struct FlatBoundary {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();      // [m]
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();      // [m/s]
  Eigen::Vector3d acceleration = Eigen::Vector3d::Zero();  // [m/s^2]
  Eigen::Vector3d jerk = Eigen::Vector3d::Zero();          // [m/s^3]
  double yaw = 0.0;                                         // [rad]
  double yaw_rate = 0.0;                                    // [rad/s]
  // Only C^4 transfers interpolate these; the thesis' (C^3) ignore them.
  Eigen::Vector3d snap = Eigen::Vector3d::Zero();          // [m/s^4]
  double yaw_acceleration = 0.0;                            // [rad/s^2]

  bool allFinite() const;
  static FlatBoundary fromFlatOutput(const FlatOutput& f);
  // As flat outputs with zero snap and yaw acceleration: how the planner checks a request's boundary
  // states, as it did before C^4 transfers (a C^4 transfer's dense check sees its start's own forces).
  FlatOutput toFlatOutput() const;
};

// A boundary state given at O_B, in the flat output a leg flown by `vehicle` is planned in: its centre of
// mass when a payload moves that off O_B (centreOfMassOutput), else unchanged.
FlatBoundary legBoundary(const VehicleParams& vehicle, const FlatBoundary& body);

struct TransferShape;

// The splines are built on normalised time s = t / T in [0, 1], where the interpolation matrices are
// constant (inverted once): a derivative of order k at t is the s-derivative divided by T^k (property
// 6). Changing T only rescales the boundary data, so evaluating many durations is cheap. create()
// also converts each knot span to its Taylor coefficients (power basis), so an evaluation is a few
// Horner steps, with no basis-function recursion.
class TransferTrajectory {
 public:
  // How smooth the splines are: kC3 the thesis' (position degree 4, yaw degree 2), kC4 one degree more.
  enum class Continuity { kC3 = 3, kC4 = 4 };
  static constexpr int kPositionDegree = 4;
  static constexpr int kPositionControlPoints = 8;
  static constexpr int kPositionSpans = kPositionControlPoints - kPositionDegree;  // 4, uniform in s
  static constexpr int kMaxExtraControlPoints = 24;
  static constexpr int kC4PositionDegree = 5, kC4PositionControlPoints = 10, kC4YawDegree = 3, kC4YawControlPoints = 6;
  static constexpr int kMaxPositionSpans = kC4PositionControlPoints - kC4PositionDegree + kMaxExtraControlPoints;
  using InteriorPoints = Eigen::Matrix<double, Eigen::Dynamic, 3, 0, kMaxExtraControlPoints, 3>;
  static constexpr int kYawDegree = 2;
  static constexpr int kYawControlPoints = 4;
  static constexpr int kYawSpans = kYawControlPoints - kYawDegree;  // 2, uniform in s
  static constexpr int kMaxYawSpans = kC4YawControlPoints - kC4YawDegree + kMaxExtraControlPoints;
  using InteriorYaw = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxExtraControlPoints, 1>;  // [rad]

  TransferTrajectory() = default;

  // Builds the interpolating splines on [0, duration]. Returns false with a reason on bad input.
  bool create(const FlatBoundary& start, const FlatBoundary& end, double duration,
              std::string* why = nullptr);
  // The same of the given continuity: kC3 is the above; kC4 fixes snap and yaw acceleration too (10
  // position and 6 yaw control points: T is still the only free variable).
  bool create(const FlatBoundary& start, const FlatBoundary& end, double duration, Continuity continuity,
              std::string* why = nullptr);
  // With interior.rows() extra control points (positions, world [m]) between the four the start fixes
  // and the four the end fixes; at most kMaxExtraControlPoints. No rows: the thesis' transfer.
  bool create(const FlatBoundary& start, const FlatBoundary& end, double duration, const InteriorPoints& interior,
              std::string* why = nullptr);
  // And interior_yaw.rows() extra control points of the yaw [rad] between the two each end fixes.
  bool create(const FlatBoundary& start, const FlatBoundary& end, double duration, const InteriorPoints& interior,
              const InteriorYaw& interior_yaw, std::string* why = nullptr);
  // And with the position spline's knot spans of the relative widths `span_widths` (one per span,
  // kPositionSpans + interior.rows() of them, each finite and > 0; empty: uniform knots, as above). The
  // boundary data still fixes the first and last four control points.
  bool create(const FlatBoundary& start, const FlatBoundary& end, double duration, const InteriorPoints& interior,
              const InteriorYaw& interior_yaw, const std::vector<double>& span_widths, std::string* why = nullptr);
  // And of the given continuity (kC4: 5 + k position spans and 3 + j yaw spans; span_widths then has
  // 5 + k entries, or none).
  bool create(const FlatBoundary& start, const FlatBoundary& end, double duration, const InteriorPoints& interior,
              const InteriorYaw& interior_yaw, const std::vector<double>& span_widths, Continuity continuity,
              std::string* why = nullptr);
  // The transfer with `extra` interior control points of the position and `extra_yaw` of the yaw, same
  // boundary data and duration, whose position and yaw are the least-squares fits of this one's (on a
  // fine grid): where a shape optimisation starts. Of this one's continuity, or of `continuity`.
  TransferTrajectory withExtraPoints(int extra, int extra_yaw = 0) const;
  TransferTrajectory withExtraPoints(int extra, int extra_yaw, Continuity continuity) const;
  // The transfer with `extra` and `extra_yaw` interior points between `start` and `end` over `duration`
  // whose position and yaw are the least-squares fits of `position` and `yaw` at the normalised times `s`
  // (all three the same length), on the position knots `span_widths` (see create); an empty transfer on
  // bad input.
  static TransferTrajectory fitted(const FlatBoundary& start, const FlatBoundary& end, double duration, int extra,
                                   int extra_yaw, const std::vector<double>& s,
                                   const std::vector<Eigen::Vector3d>& position, const std::vector<double>& yaw,
                                   const std::vector<double>& span_widths = {},
                                   Continuity continuity = Continuity::kC3);
  // The position and yaw spans of a transfer of `continuity` without extra points.
  static int baseSpans(Continuity continuity) { return continuity == Continuity::kC4 ? 5 : kPositionSpans; }
  static int baseYawSpans(Continuity continuity) { return continuity == Continuity::kC4 ? 3 : kYawSpans; }
  Continuity continuity() const { return continuity_; }
  int positionDegree() const { return continuity_ == Continuity::kC4 ? kC4PositionDegree : kPositionDegree; }
  // The extra control points (none for the thesis' transfer).
  const InteriorPoints& interiorPoints() const { return interior_; }
  const InteriorYaw& interiorYaw() const { return interior_yaw_; }
  int spans() const { return spans_; }
  bool uniformKnots() const { return uniform_; }
  const std::vector<double>& spanWidths() const { return span_widths_; }  // as created (empty: uniform)
  // The span starts in normalised time of knot spans of relative widths `span_widths`, and the end (1).
  static std::vector<double> spanStarts(const std::vector<double>& span_widths);
  // Where position span k starts in normalised time (k = 0..spans(); breaks(spans()) = 1).
  double spanStart(int k) const { return uniform_ ? double(k) / spans_ : breaks_[k]; }
  int yawSpans() const { return yaw_spans_; }

  // Flat outputs at time t in [0, duration] (t is clamped into the interval).
  FlatOutput evaluate(double t) const;
  // Flat outputs at t = s * duration, s in [0, 1] (clamped). At an interior knot the span to its right
  // is used; s = knot - 1e-12 gives the left limit of snap and yaw acceleration, which jump there.
  FlatOutput evaluateNormalised(double s) const;

  double duration() const { return duration_; }
  const FlatBoundary& start() const { return start_; }
  const FlatBoundary& end() const { return end_; }
  // What the shape optimisation chose for this transfer (duration and interior points), with where its
  // ends were; empty without extra points.
  TransferShape freeShape() const;
  // The transfer between `start` and `end` of `shape`'s duration, continuity and interior points (uniform
  // knots), each interior point moved with the ends: by the start's change of position and yaw and the
  // end's, blended linearly along the spline. Where a re-plan's shaping starts from the flown transfer
  // (PlanRequest::depart_guess): with the same ends it is that transfer.
  bool create(const FlatBoundary& start, const FlatBoundary& end, const TransferShape& shape,
              std::string* why = nullptr);
  // Interior knots of the position spline (where snap, hence torque, may jump in a C^3 transfer) [s].
  std::vector<double> interiorKnotTimes() const;
  // The position spline in time t (degree 4, or 5 for kC4; clamped knots on [0, duration]).
  BSpline positionSpline() const;

 private:
  double duration_ = 0.0;
  FlatBoundary start_, end_;
  int spans_ = kPositionSpans;
  int yaw_spans_ = kYawSpans;
  bool uniform_ = true;
  Continuity continuity_ = Continuity::kC3;
  std::vector<double> span_widths_;  // as given (non-uniform knots only)
  std::array<double, kMaxPositionSpans + 1> breaks_{};  // span starts in s (non-uniform knots only)
  InteriorPoints interior_;
  InteriorYaw interior_yaw_;
  Eigen::Matrix<double, Eigen::Dynamic, 3, 0, kC4PositionControlPoints + kMaxExtraControlPoints, 3>
      position_control_;  // in s
  // Per span k, the coefficients of (s - spanStart(k))^0..degree, one column per axis (row i: order i;
  // the last row is zero in a C^3 transfer).
  std::array<Eigen::Matrix<double, kC4PositionDegree + 1, 3>, kMaxPositionSpans> position_taylor_;
  std::array<Eigen::Vector4d, kMaxYawSpans> yaw_taylor_;
};

// A shaped transfer's free part (TransferTrajectory::freeShape): what the next plan between nearby ends can
// start from.
struct TransferShape {
  double duration = 0.0;  // [s]; <= 0: none
  TransferTrajectory::Continuity continuity = TransferTrajectory::Continuity::kC3;
  Eigen::Vector3d start_position = Eigen::Vector3d::Zero(), end_position = Eigen::Vector3d::Zero();  // [m]
  double start_yaw = 0.0, end_yaw = 0.0;                                                               // [rad]
  TransferTrajectory::InteriorPoints interior;  // world [m]
  TransferTrajectory::InteriorYaw interior_yaw;  // [rad]

  bool empty() const { return !(duration > 0.0); }
  // "" when usable (finite, a duration > 0, at most kMaxExtraControlPoints of each); else what is wrong.
  std::string validate() const;
};

}  // namespace quad_grasp_planner
