// Transfer trajectories: B-spline interpolation of flat boundary conditions (thesis section 6.5,
// the square systems A_rB P_rB = B_rB and A_psi p_psi = b_psi), solved once in normalised time.
#include "quad_grasp_planner/transfer.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>

namespace quad_grasp_planner {
namespace {

// The normalised (s in [0, 1]) splines, the inverses of their boundary-interpolation matrices, and per
// knot span the map from boundary data to Taylor coefficients at the span's start.
struct NormalisedShape {
  static constexpr int kP = TransferTrajectory::kPositionDegree, kY = TransferTrajectory::kYawDegree;
  static constexpr int kNp = TransferTrajectory::kPositionControlPoints;
  static constexpr int kNy = TransferTrajectory::kYawControlPoints;
  BSpline position;
  BSpline yaw;
  Eigen::Matrix<double, kNp, kNp> position_inverse;
  Eigen::Matrix4d yaw_inverse;
  std::array<Eigen::Matrix<double, kP + 1, kNp>, TransferTrajectory::kPositionSpans> position_taylor;
  std::array<Eigen::Matrix<double, kY + 1, kNy>, TransferTrajectory::kYawSpans> yaw_taylor;

  NormalisedShape() {
    position = BSpline(kP, BSpline::clampedUniformKnots(kP, kNp, 0.0, 1.0), Eigen::MatrixXd::Zero(kNp, 1));
    yaw = BSpline(kY, BSpline::clampedUniformKnots(kY, kNy, 0.0, 1.0), Eigen::MatrixXd::Zero(kNy, 1));
    position_inverse = position.boundaryMatrix(kNp / 2).inverse();
    yaw_inverse = yaw.boundaryMatrix(kNy / 2).inverse();
    taylorMaps<kP>(position, position_inverse, &position_taylor);
    taylorMaps<kY>(yaw, yaw_inverse, &yaw_taylor);
  }

  // Row i of map k: the i-th s-derivative at the start of span k (from its right) divided by i!, as a
  // linear function of the boundary data (through the control points, control = inverse * data).
  template <int kDegree, int kN, size_t kSpans>
  static void taylorMaps(const BSpline& spline, const Eigen::Matrix<double, kN, kN>& inverse,
                         std::array<Eigen::Matrix<double, kDegree + 1, kN>, kSpans>* maps) {
    for (size_t k = 0; k < kSpans; ++k) {
      int span = 0;
      const BSpline::BasisTable d = spline.basisDerivatives(double(k) / kSpans, kDegree, &span);
      double factorial = 1.0;
      for (int i = 0; i <= kDegree; ++i) {
        if (i > 0) factorial *= i;
        (*maps)[k].row(i) = (d.row(i).head(kDegree + 1) / factorial) * inverse.middleRows(span - kDegree, kDegree + 1);
      }
    }
  }
};

const NormalisedShape& shape() {
  static const NormalisedShape instance;  // thread-safe initialisation
  return instance;
}

// A clamped spline of degree `degree` with 2 * fixed + extra control points in s: the first and last
// `fixed` control points from the boundary data (derivatives 0..fixed-1 at s = 0 and s = 1 involve only
// those), and per span the map from all control points to its Taylor coefficients. The position uses
// (4, 4, k), the yaw (2, 2, k). Knots uniform, or at the span starts `breaks` (spans + 1 of them, 0 to 1).
struct ExtendedShape {
  int degree = 0, fixed = 0, points = 0;
  Eigen::MatrixXd head_inverse, tail_inverse;
  std::vector<Eigen::MatrixXd> taylor;  // per span, (degree + 1) x points

  ExtendedShape(int degree_, int fixed_, int extra, const double* breaks = nullptr)
      : degree(degree_), fixed(fixed_), points(2 * fixed_ + extra) {
    const int spans = points - degree;
    Eigen::VectorXd knots = BSpline::clampedUniformKnots(degree, points, 0.0, 1.0);
    if (breaks != nullptr) {
      for (int k = 1; k < spans; ++k) knots(degree + k) = breaks[k];
    }
    const BSpline spline(degree, knots, Eigen::MatrixXd::Zero(points, 1));
    const Eigen::MatrixXd A = spline.boundaryMatrix(fixed);
    head_inverse = A.block(0, 0, fixed, fixed).inverse();
    tail_inverse = A.block(fixed, points - fixed, fixed, fixed).inverse();
    for (int k = 0; k < spans; ++k) {
      int span = 0;
      const BSpline::BasisTable d =
          spline.basisDerivatives(breaks != nullptr ? breaks[k] : double(k) / spans, degree, &span);
      Eigen::MatrixXd map = Eigen::MatrixXd::Zero(degree + 1, points);
      double factorial = 1.0;
      for (int i = 0; i <= degree; ++i) {
        if (i > 0) factorial *= i;
        map.row(i).segment(span - degree, degree + 1) = d.row(i).head(degree + 1) / factorial;
      }
      taylor.push_back(map);
    }
  }
};

std::vector<ExtendedShape> allExtendedShapes(int degree, int fixed) {
  std::vector<ExtendedShape> all;
  for (int k = 0; k <= TransferTrajectory::kMaxExtraControlPoints; ++k) all.emplace_back(degree, fixed, k);
  return all;
}

using Continuity = TransferTrajectory::Continuity;

// A boundary's derivatives of orders 0..orders-1 in normalised time (row i: the i-th time derivative
// times T^i), of the position (orders <= 5: up to snap) and of the yaw (orders <= 3).
Eigen::Matrix<double, Eigen::Dynamic, 3, 0, 5, 3> positionData(const FlatBoundary& b, double T, int orders) {
  const Eigen::Vector3d* d[5] = {&b.position, &b.velocity, &b.acceleration, &b.jerk, &b.snap};
  Eigen::Matrix<double, Eigen::Dynamic, 3, 0, 5, 3> m(orders, 3);
  double scale = 1.0;
  for (int i = 0; i < orders; ++i, scale *= T) m.row(i) = scale * d[i]->transpose();
  return m;
}

Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 3, 1> yawData(const FlatBoundary& b, double T, int orders) {
  const double d[3] = {b.yaw, b.yaw_rate, b.yaw_acceleration};
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 3, 1> m(orders);
  double scale = 1.0;
  for (int i = 0; i < orders; ++i, scale *= T) m(i) = scale * d[i];
  return m;
}

const ExtendedShape& extendedShape(int extra, Continuity continuity = Continuity::kC3) {
  using T = TransferTrajectory;
  static const std::vector<ExtendedShape> c3 = allExtendedShapes(T::kPositionDegree, T::kPositionControlPoints / 2);
  static const std::vector<ExtendedShape> c4 = allExtendedShapes(T::kC4PositionDegree, T::kC4PositionControlPoints / 2);
  return (continuity == Continuity::kC4 ? c4 : c3)[extra];
}

const ExtendedShape& extendedYawShape(int extra, Continuity continuity = Continuity::kC3) {
  using T = TransferTrajectory;
  static const std::vector<ExtendedShape> c3 = allExtendedShapes(T::kYawDegree, T::kYawControlPoints / 2);
  static const std::vector<ExtendedShape> c4 = allExtendedShapes(T::kC4YawDegree, T::kC4YawControlPoints / 2);
  return (continuity == Continuity::kC4 ? c4 : c3)[extra];
}

}  // namespace

bool FlatBoundary::allFinite() const {
  return position.allFinite() && velocity.allFinite() && acceleration.allFinite() &&
         jerk.allFinite() && std::isfinite(yaw) && std::isfinite(yaw_rate) && snap.allFinite() &&
         std::isfinite(yaw_acceleration);
}

FlatBoundary FlatBoundary::fromFlatOutput(const FlatOutput& f) {
  FlatBoundary b;
  b.position = f.position;
  b.velocity = f.velocity;
  b.acceleration = f.acceleration;
  b.jerk = f.jerk;
  b.yaw = f.yaw;
  b.yaw_rate = f.yaw_rate;
  b.snap = f.snap;
  b.yaw_acceleration = f.yaw_acceleration;
  return b;
}

FlatOutput FlatBoundary::toFlatOutput() const {
  FlatOutput f;
  f.position = position;
  f.velocity = velocity;
  f.acceleration = acceleration;
  f.jerk = jerk;
  f.yaw = yaw;
  f.yaw_rate = yaw_rate;
  return f;
}

FlatBoundary legBoundary(const VehicleParams& vehicle, const FlatBoundary& body) {
  if (vehicle.com_offset.isZero(0.0)) return body;
  const FlatOutput com = centreOfMassOutput(vehicle, body.toFlatOutput());  // R and w need no snap
  FlatBoundary out = body;
  out.position = com.position;
  out.velocity = com.velocity;
  return out;
}

bool TransferTrajectory::create(const FlatBoundary& start, const FlatBoundary& end,
                                double duration, std::string* why) {
  if (!(duration > 0.0) || !std::isfinite(duration)) {
    if (why != nullptr) *why = "transfer duration must be finite and > 0";
    return false;
  }
  if (!start.allFinite() || !end.allFinite()) {
    if (why != nullptr) *why = "non-finite transfer boundary condition";
    return false;
  }
  // d^k/ds^k = T^k d^k/dt^k: scale the boundary derivatives into normalised time.
  const double T = duration, T2 = T * T, T3 = T2 * T;
  Eigen::Matrix<double, 8, 3> b;
  b.row(0) = start.position.transpose();
  b.row(1) = T * start.velocity.transpose();
  b.row(2) = T2 * start.acceleration.transpose();
  b.row(3) = T3 * start.jerk.transpose();
  b.row(4) = end.position.transpose();
  b.row(5) = T * end.velocity.transpose();
  b.row(6) = T2 * end.acceleration.transpose();
  b.row(7) = T3 * end.jerk.transpose();
  const Eigen::Vector4d y(start.yaw, T * start.yaw_rate, end.yaw, T * end.yaw_rate);
  const NormalisedShape& n = shape();
  position_control_ = n.position_inverse * b;
  for (int k = 0; k < kPositionSpans; ++k) {
    position_taylor_[k].topRows<kPositionDegree + 1>() = n.position_taylor[k] * b;
    position_taylor_[k].row(kC4PositionDegree).setZero();
  }
  for (int k = 0; k < kYawSpans; ++k) {
    yaw_taylor_[k].head<kYawDegree + 1>() = n.yaw_taylor[k] * y;
    yaw_taylor_[k](kC4YawDegree) = 0.0;
  }
  duration_ = duration;
  start_ = start;
  end_ = end;
  spans_ = kPositionSpans;
  yaw_spans_ = kYawSpans;
  uniform_ = true;
  continuity_ = Continuity::kC3;
  span_widths_.clear();
  interior_.resize(0, 3);
  interior_yaw_.resize(0);
  return true;
}

bool TransferTrajectory::create(const FlatBoundary& start, const FlatBoundary& end, double duration,
                                Continuity continuity, std::string* why) {
  if (continuity == Continuity::kC3) return create(start, end, duration, why);
  return create(start, end, duration, InteriorPoints(), InteriorYaw(), {}, continuity, why);
}

TransferTrajectory TransferTrajectory::withExtraPoints(int extra, int extra_yaw) const {
  return withExtraPoints(extra, extra_yaw, continuity_);
}

TransferTrajectory TransferTrajectory::withExtraPoints(int extra, int extra_yaw, Continuity continuity) const {
  if (duration_ <= 0.0) return TransferTrajectory();
  const int samples = 40 * (std::max(std::clamp(extra, 0, kMaxExtraControlPoints),
                                     std::clamp(extra_yaw, 0, kMaxExtraControlPoints)) + kPositionSpans);
  std::vector<double> s(samples + 1), yaw(samples + 1);
  std::vector<Eigen::Vector3d> position(samples + 1);
  for (int j = 0; j <= samples; ++j) {
    s[j] = double(j) / samples;
    const FlatOutput mine = evaluateNormalised(s[j]);
    position[j] = mine.position;
    yaw[j] = mine.yaw;
  }
  return fitted(start_, end_, duration_, extra, extra_yaw, s, position, yaw, {}, continuity);
}

TransferTrajectory TransferTrajectory::fitted(const FlatBoundary& start, const FlatBoundary& end, double duration,
                                              int extra, int extra_yaw, const std::vector<double>& s,
                                              const std::vector<Eigen::Vector3d>& position,
                                              const std::vector<double>& yaw,
                                              const std::vector<double>& span_widths, Continuity continuity) {
  TransferTrajectory out;
  extra = std::clamp(extra, 0, kMaxExtraControlPoints);
  extra_yaw = std::clamp(extra_yaw, 0, kMaxExtraControlPoints);
  const int n = static_cast<int>(s.size());
  if (duration <= 0.0 || n == 0 || position.size() != s.size() || yaw.size() != s.size()) return out;
  // Position and yaw are linear in the interior points: p(s) = p0(s) + B(s) P, with p0 the spline for
  // P = 0; B's column i is the response to a unit point i.
  const InteriorPoints zero = InteriorPoints::Zero(extra, 3);
  const InteriorYaw zero_yaw = InteriorYaw::Zero(extra_yaw);
  TransferTrajectory base;
  if (!base.create(start, end, duration, zero, zero_yaw, span_widths, continuity)) return out;
  Eigen::MatrixXd B(n, extra), residual(n, 3), B_yaw(n, extra_yaw);
  Eigen::VectorXd residual_yaw(n);
  std::vector<FlatOutput> at_base(n);  // p0 at the samples, evaluated once
  for (int j = 0; j < n; ++j) {
    at_base[j] = base.evaluateNormalised(s[j]);
    residual.row(j) = (position[j] - at_base[j].position).transpose();
    residual_yaw(j) = yaw[j] - at_base[j].yaw;
  }
  for (int i = 0; i < std::max(extra, extra_yaw); ++i) {
    InteriorPoints unit = zero;
    InteriorYaw unit_yaw = zero_yaw;
    if (i < extra) unit.row(i).setOnes();
    if (i < extra_yaw) unit_yaw(i) = 1.0;
    TransferTrajectory probe;
    probe.create(start, end, duration, unit, unit_yaw, span_widths, continuity);
    for (int j = 0; j < n; ++j) {
      const FlatOutput p = probe.evaluateNormalised(s[j]);
      if (i < extra) B(j, i) = (p.position - at_base[j].position).x();
      if (i < extra_yaw) B_yaw(j, i) = p.yaw - at_base[j].yaw;
    }
  }
  const InteriorPoints fit = extra > 0 ? InteriorPoints(B.colPivHouseholderQr().solve(residual)) : zero;
  const InteriorYaw fit_yaw = extra_yaw > 0 ? InteriorYaw(B_yaw.colPivHouseholderQr().solve(residual_yaw)) : zero_yaw;
  out.create(start, end, duration, fit, fit_yaw, span_widths, continuity);
  return out;
}

TransferShape TransferTrajectory::freeShape() const {
  TransferShape s;
  if (interior_.rows() == 0 && interior_yaw_.rows() == 0) return s;
  s.duration = duration_;
  s.continuity = continuity_;
  s.start_position = start_.position;
  s.end_position = end_.position;
  s.start_yaw = start_.yaw;
  s.end_yaw = end_.yaw;
  s.interior = interior_;
  s.interior_yaw = interior_yaw_;
  return s;
}

std::string TransferShape::validate() const {
  if (!(duration > 0.0) || !std::isfinite(duration)) return "its duration must be finite and > 0";
  if (interior.rows() > TransferTrajectory::kMaxExtraControlPoints ||
      interior_yaw.rows() > TransferTrajectory::kMaxExtraControlPoints) {
    return "it has more than " + std::to_string(TransferTrajectory::kMaxExtraControlPoints) + " extra control points";
  }
  if (!start_position.allFinite() || !end_position.allFinite() || !std::isfinite(start_yaw) ||
      !std::isfinite(end_yaw) || !interior.allFinite() || !interior_yaw.allFinite()) {
    return "it is not finite";
  }
  return "";
}

bool TransferTrajectory::create(const FlatBoundary& start, const FlatBoundary& end, const TransferShape& shape,
                                std::string* why) {
  const std::string bad = shape.validate();
  if (!bad.empty()) {
    if (why != nullptr) *why = "transfer shape: " + bad;
    return false;
  }
  // Point i of k sits about (i + 1) / (k + 1) of the way along the spline (its Greville abscissa, nearly).
  InteriorPoints interior = shape.interior;
  const Eigen::Vector3d moved_start = start.position - shape.start_position, moved_end = end.position - shape.end_position;
  for (int i = 0; i < interior.rows(); ++i) {
    const double w = double(i + 1) / double(interior.rows() + 1);
    interior.row(i) += ((1.0 - w) * moved_start + w * moved_end).transpose();
  }
  InteriorYaw interior_yaw = shape.interior_yaw;
  for (int i = 0; i < interior_yaw.rows(); ++i) {
    const double w = double(i + 1) / double(interior_yaw.rows() + 1);
    interior_yaw(i) += (1.0 - w) * (start.yaw - shape.start_yaw) + w * (end.yaw - shape.end_yaw);
  }
  return create(start, end, shape.duration, interior, interior_yaw, {}, shape.continuity, why);
}

bool TransferTrajectory::create(const FlatBoundary& start, const FlatBoundary& end, double duration,
                                const InteriorPoints& interior, std::string* why) {
  return create(start, end, duration, interior, InteriorYaw(), why);
}

bool TransferTrajectory::create(const FlatBoundary& start, const FlatBoundary& end, double duration,
                                const InteriorPoints& interior, const InteriorYaw& interior_yaw, std::string* why) {
  return create(start, end, duration, interior, interior_yaw, {}, why);
}

bool TransferTrajectory::create(const FlatBoundary& start, const FlatBoundary& end, double duration,
                                const InteriorPoints& interior, const InteriorYaw& interior_yaw,
                                const std::vector<double>& span_widths, std::string* why) {
  return create(start, end, duration, interior, interior_yaw, span_widths, Continuity::kC3, why);
}

bool TransferTrajectory::create(const FlatBoundary& start, const FlatBoundary& end, double duration,
                                const InteriorPoints& interior, const InteriorYaw& interior_yaw,
                                const std::vector<double>& span_widths, Continuity continuity, std::string* why) {
  if (!span_widths.empty()) {
    bool ok = static_cast<int>(span_widths.size()) == baseSpans(continuity) + interior.rows();
    for (double w : span_widths) ok = ok && std::isfinite(w) && w > 0.0;
    if (!ok) {
      if (why != nullptr) {
        *why = continuity == Continuity::kC4
                   ? "span widths: one finite width > 0 per position span (5 + the extra points)"
                   : "span widths: one finite width > 0 per position span (4 + the extra points)";
      }
      return false;
    }
  }
  if (interior.rows() > kMaxExtraControlPoints || !interior.allFinite() ||
      interior_yaw.rows() > kMaxExtraControlPoints || !interior_yaw.allFinite()) {
    if (why != nullptr) *why = "at most 24 finite extra control points of the position, and 24 of the yaw";
    return false;
  }
  if (!create(start, end, duration, why)) return false;  // validates; the thesis' splines
  const bool c4 = continuity == Continuity::kC4;
  const int yaw_degree = c4 ? kC4YawDegree : kYawDegree, yaw_fixed = yaw_degree;  // 2 or 3 each end
  if (interior_yaw.rows() > 0 || c4) {
    const ExtendedShape& e = extendedYawShape(static_cast<int>(interior_yaw.rows()), continuity);
    Eigen::VectorXd control(e.points);
    control.head(yaw_fixed) = e.head_inverse * yawData(start, duration, yaw_fixed);
    control.segment(yaw_fixed, interior_yaw.rows()) = interior_yaw;
    control.tail(yaw_fixed) = e.tail_inverse * yawData(end, duration, yaw_fixed);
    yaw_spans_ = e.points - yaw_degree;
    for (int k = 0; k < yaw_spans_; ++k) {
      yaw_taylor_[k].setZero();
      yaw_taylor_[k].head(yaw_degree + 1) = e.taylor[k] * control;
    }
    interior_yaw_ = interior_yaw;
  }
  continuity_ = continuity;
  if (interior.rows() == 0 && span_widths.empty() && !c4) return true;
  const int degree = c4 ? kC4PositionDegree : kPositionDegree, fixed = degree;  // 4 or 5 each end
  std::optional<ExtendedShape> own;  // non-uniform knots: this transfer's own shape
  if (!span_widths.empty()) {
    const std::vector<double> starts = spanStarts(span_widths);
    std::copy(starts.begin(), starts.end(), breaks_.begin());
    own.emplace(degree, fixed, static_cast<int>(interior.rows()), breaks_.data());
    uniform_ = false;
    span_widths_ = span_widths;
  }
  const ExtendedShape& e = own ? *own : extendedShape(static_cast<int>(interior.rows()), continuity);
  position_control_.resize(e.points, 3);
  position_control_.topRows(fixed) = e.head_inverse * positionData(start, duration, fixed);
  position_control_.middleRows(fixed, interior.rows()) = interior;
  position_control_.bottomRows(fixed) = e.tail_inverse * positionData(end, duration, fixed);
  spans_ = e.points - degree;
  for (int k = 0; k < spans_; ++k) {
    position_taylor_[k].setZero();
    position_taylor_[k].topRows(degree + 1) = e.taylor[k] * position_control_;
  }
  interior_ = interior;
  return true;
}

std::vector<double> TransferTrajectory::spanStarts(const std::vector<double>& span_widths) {
  const double total = std::accumulate(span_widths.begin(), span_widths.end(), 0.0);
  std::vector<double> starts(span_widths.size() + 1, 0.0);
  for (size_t k = 1; k < span_widths.size(); ++k) starts[k] = starts[k - 1] + span_widths[k - 1] / total;
  starts.back() = 1.0;
  return starts;
}

FlatOutput TransferTrajectory::evaluateNormalised(double s) const {
  static_assert(kPositionDegree == 4 && kYawDegree == 2 && kC4PositionDegree == 5 && kC4YawDegree == 3,
                "the Horner steps below are written out for these degrees");
  s = std::clamp(s, 0.0, 1.0);
  int k = std::min(spans_ - 1, static_cast<int>(s * spans_));
  if (!uniform_) {
    k = std::clamp(static_cast<int>(std::upper_bound(breaks_.begin(), breaks_.begin() + spans_, s) - breaks_.begin()) - 1,
                   0, spans_ - 1);
  }
  const double u = s - spanStart(k);
  const Eigen::Matrix<double, kC4PositionDegree + 1, 3>& c = position_taylor_[k];
  const int j = std::min(yaw_spans_ - 1, static_cast<int>(s * yaw_spans_));
  const double v = s - double(j) / yaw_spans_;
  const Eigen::Vector4d& a = yaw_taylor_[j];
  const double inv = 1.0 / duration_, inv2 = inv * inv;
  FlatOutput f;  // Horner in u for each derivative of sum_i c_i u^i
  if (continuity_ == Continuity::kC4) {
    f.position = (c.row(0) + u * (c.row(1) + u * (c.row(2) + u * (c.row(3) + u * (c.row(4) + u * c.row(5)))))).transpose();
    f.velocity =
        (c.row(1) + u * (2.0 * c.row(2) + u * (3.0 * c.row(3) + u * (4.0 * c.row(4) + u * 5.0 * c.row(5))))).transpose() * inv;
    f.acceleration = (2.0 * c.row(2) + u * (6.0 * c.row(3) + u * (12.0 * c.row(4) + u * 20.0 * c.row(5)))).transpose() * inv2;
    f.jerk = (6.0 * c.row(3) + u * (24.0 * c.row(4) + u * 60.0 * c.row(5))).transpose() * (inv2 * inv);
    f.snap = (24.0 * c.row(4) + u * 120.0 * c.row(5)).transpose() * (inv2 * inv2);
    f.yaw = a(0) + v * (a(1) + v * (a(2) + v * a(3)));
    f.yaw_rate = (a(1) + v * (2.0 * a(2) + v * 3.0 * a(3))) * inv;
    f.yaw_acceleration = (2.0 * a(2) + v * 6.0 * a(3)) * inv2;
    return f;
  }
  f.position = (c.row(0) + u * (c.row(1) + u * (c.row(2) + u * (c.row(3) + u * c.row(4))))).transpose();
  f.velocity = (c.row(1) + u * (2.0 * c.row(2) + u * (3.0 * c.row(3) + u * 4.0 * c.row(4)))).transpose() * inv;
  f.acceleration = (2.0 * c.row(2) + u * (6.0 * c.row(3) + u * 12.0 * c.row(4))).transpose() * inv2;
  f.jerk = (6.0 * c.row(3) + u * 24.0 * c.row(4)).transpose() * (inv2 * inv);
  f.snap = (24.0 * c.row(4)).transpose() * (inv2 * inv2);
  f.yaw = a(0) + v * (a(1) + v * a(2));
  f.yaw_rate = (a(1) + 2.0 * v * a(2)) * inv;
  f.yaw_acceleration = 2.0 * a(2) * inv2;
  return f;
}

FlatOutput TransferTrajectory::evaluate(double t) const {
  return evaluateNormalised(duration_ > 0.0 ? t / duration_ : 0.0);
}

std::vector<double> TransferTrajectory::interiorKnotTimes() const {
  std::vector<double> knots;
  for (int k = 1; k < spans_; ++k) knots.push_back(uniform_ ? duration_ * k / spans_ : duration_ * breaks_[k]);
  return knots;
}

BSpline TransferTrajectory::positionSpline() const {
  const int points = static_cast<int>(position_control_.rows()), degree = positionDegree();
  Eigen::VectorXd knots = BSpline::clampedUniformKnots(degree, points, 0.0, duration_);
  if (!uniform_) {
    for (int k = 1; k < spans_; ++k) knots(degree + k) = duration_ * breaks_[k];
  }
  return BSpline(degree, knots, position_control_);
}

}  // namespace quad_grasp_planner
