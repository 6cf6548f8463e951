// Clamped B-splines: knot vectors, Cox-de Boor basis functions and their derivatives (thesis
// section 6.5, properties 1-10; algorithms A2.1/A2.3 of Piegl & Tiller, "The NURBS Book"), and
// interpolation of boundary derivatives at both ends (the square systems A P = B of section 6.5).
#pragma once

#include <Eigen/Core>
#include <string>

namespace quad_grasp_planner {

class BSpline {
 public:
  static constexpr int kMaxDegree = 7;
  // Basis-derivative table of at most (kMaxDegree + 1) x (kMaxDegree + 1) entries: no heap use.
  using BasisTable = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxDegree + 1,
                                   kMaxDegree + 1>;

  BSpline() = default;
  // control_points: one row per control point, one column per dimension.
  // Requires knots.size() == control_points.rows() + degree + 1, non-decreasing knots and
  // degree <= kMaxDegree.
  BSpline(int degree, Eigen::VectorXd knots, Eigen::MatrixXd control_points);

  // Clamped knot vector on [t0, t1]: degree+1 copies of each end, uniform simple interior knots.
  static Eigen::VectorXd clampedUniformKnots(int degree, int num_control_points, double t0,
                                             double t1);

  // The spline on clampedUniformKnots(degree, 2K, t0, t1) whose derivatives of order 0..K-1 at t0
  // and t1 are the rows of start and end (K rows each, one column per dimension). Returns false
  // (and leaves *out alone) when the system is singular or the data is not finite.
  static bool interpolateBoundary(int degree, double t0, double t1, const Eigen::MatrixXd& start,
                                  const Eigen::MatrixXd& end, BSpline* out, std::string* why);

  // The interpolation matrix of section 6.5: rows are the derivatives 0..k-1 of every basis function
  // at the start of the domain, then at its end (square when the spline has 2k control points).
  Eigen::MatrixXd boundaryMatrix(int k) const;

  // Index of the knot span containing t (t clamped to the domain; t1 belongs to the last span).
  int findSpan(double t) const;
  // Derivatives of order 0..max_order of the degree+1 basis functions that are non-zero on the
  // span of t: result(k, j) = d^k/dt^k B_{span-degree+j}(t). Orders above the degree are zero.
  // max_order <= kMaxDegree.
  BasisTable basisDerivatives(double t, int max_order, int* span) const;
  // Row k: the k-th derivative of the spline at t, k = 0..max_order.
  Eigen::MatrixXd evaluate(double t, int max_order) const;

  int degree() const { return degree_; }
  const Eigen::VectorXd& knots() const { return knots_; }
  const Eigen::MatrixXd& controlPoints() const { return control_points_; }
  double startTime() const { return knots_(degree_); }
  double endTime() const { return knots_(knots_.size() - degree_ - 1); }

 private:
  int degree_ = 0;
  Eigen::VectorXd knots_;
  Eigen::MatrixXd control_points_;
};

}  // namespace quad_grasp_planner
