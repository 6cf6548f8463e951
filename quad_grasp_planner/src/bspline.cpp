// B-spline basis functions and derivatives (Cox-de Boor recursion in the triangular form of
// Piegl & Tiller A2.1 and A2.3), thesis section 6.5 property 10; boundary interpolation (6.5).
#include "quad_grasp_planner/bspline.h"

#include <Eigen/LU>
#include <algorithm>
#include <cassert>
#include <utility>

namespace quad_grasp_planner {

BSpline::BSpline(int degree, Eigen::VectorXd knots, Eigen::MatrixXd control_points)
    : degree_(degree), knots_(std::move(knots)), control_points_(std::move(control_points)) {
  assert(knots_.size() == control_points_.rows() + degree_ + 1);
  assert(degree_ <= kMaxDegree);
}

Eigen::VectorXd BSpline::clampedUniformKnots(int degree, int num_control_points, double t0,
                                             double t1) {
  const int num_knots = num_control_points + degree + 1;
  const int num_interior = num_control_points - degree - 1;
  Eigen::VectorXd knots(num_knots);
  for (int i = 0; i <= degree; ++i) {
    knots(i) = t0;
    knots(num_knots - 1 - i) = t1;
  }
  for (int i = 1; i <= num_interior; ++i) {
    knots(degree + i) = t0 + (t1 - t0) * static_cast<double>(i) / (num_interior + 1);
  }
  return knots;
}

int BSpline::findSpan(double t) const {
  const int n = static_cast<int>(control_points_.rows()) - 1;
  if (t >= knots_(n + 1)) return n;
  if (t <= knots_(degree_)) return degree_;
  int low = degree_, high = n + 1, mid = (low + high) / 2;
  while (t < knots_(mid) || t >= knots_(mid + 1)) {
    if (t < knots_(mid)) {
      high = mid;
    } else {
      low = mid;
    }
    mid = (low + high) / 2;
  }
  return mid;
}

BSpline::BasisTable BSpline::basisDerivatives(double t, int max_order, int* span_out) const {
  using Square = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxDegree + 1, kMaxDegree + 1>;
  using Column = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxDegree + 1, 1>;
  const int p = degree_;
  const int span = findSpan(t);
  t = std::clamp(t, startTime(), endTime());
  Square ndu(p + 1, p + 1);
  Column left(p + 1), right(p + 1);
  ndu(0, 0) = 1.0;
  for (int j = 1; j <= p; ++j) {
    left(j) = t - knots_(span + 1 - j);
    right(j) = knots_(span + j) - t;
    double saved = 0.0;
    for (int r = 0; r < j; ++r) {
      ndu(j, r) = right(r + 1) + left(j - r);  // knot differences (lower triangle)
      const double temp = ndu(r, j - 1) / ndu(j, r);
      ndu(r, j) = saved + right(r + 1) * temp;  // basis functions (upper triangle)
      saved = left(j - r) * temp;
    }
    ndu(j, j) = saved;
  }
  BasisTable ders = BasisTable::Zero(max_order + 1, p + 1);
  for (int j = 0; j <= p; ++j) ders(0, j) = ndu(j, p);
  const int n = std::min(max_order, p);
  Eigen::Matrix<double, 2, Eigen::Dynamic, 0, 2, kMaxDegree + 1> a(2, p + 1);
  for (int r = 0; r <= p; ++r) {
    int s1 = 0, s2 = 1;
    a(0, 0) = 1.0;
    for (int k = 1; k <= n; ++k) {
      double d = 0.0;
      const int rk = r - k, pk = p - k;
      if (r >= k) {
        a(s2, 0) = a(s1, 0) / ndu(pk + 1, rk);
        d = a(s2, 0) * ndu(rk, pk);
      }
      const int j1 = rk >= -1 ? 1 : -rk;
      const int j2 = (r - 1 <= pk) ? k - 1 : p - r;
      for (int j = j1; j <= j2; ++j) {
        a(s2, j) = (a(s1, j) - a(s1, j - 1)) / ndu(pk + 1, rk + j);
        d += a(s2, j) * ndu(rk + j, pk);
      }
      if (r <= pk) {
        a(s2, k) = -a(s1, k - 1) / ndu(pk + 1, r);
        d += a(s2, k) * ndu(r, pk);
      }
      ders(k, r) = d;
      std::swap(s1, s2);
    }
  }
  double factor = p;
  for (int k = 1; k <= n; ++k) {
    ders.row(k) *= factor;
    factor *= (p - k);
  }
  if (span_out != nullptr) *span_out = span;
  return ders;
}

Eigen::MatrixXd BSpline::evaluate(double t, int max_order) const {
  int span = 0;
  const BasisTable ders = basisDerivatives(t, max_order, &span);
  return ders * control_points_.middleRows(span - degree_, degree_ + 1);
}

Eigen::MatrixXd BSpline::boundaryMatrix(int k) const {
  const int n = static_cast<int>(control_points_.rows());
  Eigen::MatrixXd a = Eigen::MatrixXd::Zero(2 * k, n);
  for (int side = 0; side < 2; ++side) {
    int span = 0;
    const BasisTable ders = basisDerivatives(side == 0 ? startTime() : endTime(), k - 1, &span);
    a.block(side * k, span - degree_, k, degree_ + 1) = ders;
  }
  return a;
}

bool BSpline::interpolateBoundary(int degree, double t0, double t1, const Eigen::MatrixXd& start,
                                  const Eigen::MatrixXd& end, BSpline* out, std::string* why) {
  const int k = static_cast<int>(start.rows());
  const int n = 2 * k;
  const auto fail = [why](const char* reason) {
    if (why != nullptr) *why = reason;
    return false;
  };
  if (end.rows() != k || end.cols() != start.cols()) return fail("boundary sizes differ");
  if (!(t1 > t0) || !std::isfinite(t0) || !std::isfinite(t1)) return fail("need t0 < t1, finite");
  if (!start.allFinite() || !end.allFinite()) return fail("non-finite boundary condition");
  if (degree > kMaxDegree) return fail("degree above BSpline::kMaxDegree");
  if (k > degree) return fail("more boundary derivatives than the degree allows");
  if (n < degree + 1) return fail("too few control points for the degree");
  const BSpline shape(degree, clampedUniformKnots(degree, n, t0, t1), Eigen::MatrixXd::Zero(n, start.cols()));
  const Eigen::MatrixXd a = shape.boundaryMatrix(k);
  Eigen::MatrixXd b(n, start.cols());
  b << start, end;
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(a);
  if (!lu.isInvertible()) return fail("singular interpolation system");
  *out = BSpline(degree, shape.knots(), lu.solve(b));
  return true;
}

}  // namespace quad_grasp_planner
