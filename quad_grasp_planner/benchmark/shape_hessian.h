// The Lagrangian's Hessian of the transfer shape optimisation, sum_i lambda_i d2c_i/dz2 over its sampled
// constraints (src/shape_constraints.h): for spline_space_benchmark --exact-hessian, which asks whether
// second-order information shortens the shaping's path (doc/optimality.md, "Second-order information").
// The planner does not use it: its SQP keeps a BFGS matrix. A gtest (test_optimality) checks it against
// central differences of the constraint Jacobian.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "shape_constraints.h"

namespace quad_grasp_planner {
namespace benchmark {

// du/dz at sample j for a duration T: the twelve flat inputs (acceleration, jerk, snap, yaw and its two
// rates) against the interior points whose basis functions are nonzero there (`columns`: their variables).
inline Eigen::Matrix<double, detail::ShapeConstraints::kFlatInputs, Eigen::Dynamic> flatPerPoint(
    const detail::ShapeConstraints& c, size_t j, double T, std::vector<int>* columns) {
  constexpr int kInputs = detail::ShapeConstraints::kFlatInputs;
  const double inv[5] = {1.0, 1.0 / T, 1.0 / (T * T), 1.0 / (T * T * T), 1.0 / (T * T * T * T)};
  const auto& B = c.position_basis[j];
  const auto& Y = c.yaw_basis[j];
  const auto [p_first, p_end] = c.position_support[j];
  const auto [y_first, y_end] = c.yaw_support[j];
  columns->clear();
  for (int i = p_first; i < p_end; ++i) {
    for (int a = 0; a < 3; ++a) columns->push_back(1 + 3 * i + a);
  }
  for (int i = y_first; i < y_end; ++i) columns->push_back(1 + 3 * c.extra + i);
  Eigen::Matrix<double, kInputs, Eigen::Dynamic> A = Eigen::Matrix<double, kInputs, Eigen::Dynamic>::Zero(kInputs, columns->size());
  int col = 0;
  for (int i = p_first; i < p_end; ++i) {
    for (int a = 0; a < 3; ++a, ++col) {
      A(a, col) = B(2, i) * inv[2];
      A(3 + a, col) = B(3, i) * inv[3];
      A(6 + a, col) = B(4, i) * inv[4];
    }
  }
  for (int i = y_first; i < y_end; ++i, ++col) {
    A(9, col) = Y(0, i);
    A(10, col) = Y(1, i) * inv[1];
    A(11, col) = Y(2, i) * inv[2];
  }
  return A;
}

// H = sum_i lambda_i d2c_i/dz2 (n x n) over the samples whose rows carry a multiplier. For a fixed T the
// flat inputs are linear in the interior points, so that block is A' G A per sample, G the Hessian of
// lambda_j' c in the flat inputs: forward differences of D' lambda_j in the eight inputs c is not affine
// in, zero between the affine ones (the snap and the yaw acceleration). T's row and column by central
// differences of the points' gradient and of lambda' c.
inline void lagrangianHessian(detail::ShapeConstraints* c, const double* z, const double* lambda, Eigen::MatrixXd* H_out) {
  using detail::kPerSample;
  using detail::ShapeConstraints;
  constexpr int kInputs = ShapeConstraints::kFlatInputs;
  using Rows = Eigen::Matrix<double, kPerSample, 1>;
  const int n = 1 + 3 * c->extra + c->extra_yaw;
  Eigen::MatrixXd& H = *H_out;
  H.setZero(n, n);
  c->build(z);
  const double T = z[0];
  const double h_T = 1e-4 * std::max(1.0, T);
  TransferTrajectory plus, minus;
  c->build(z, T + h_T, &plus);
  c->build(z, T - h_T, &minus);
  std::vector<int> columns, unused;
  VehicleState state, other;
  FlatAttitude attitude, other_attitude;
  ShapeConstraints::FlatJacobian D0, D;
  for (size_t j = 0; j < c->grid.size(); ++j) {
    const Eigen::Map<const Rows> lam(lambda + kPerSample * j);
    if (!(lam.array() != 0.0).any()) continue;
    const FlatOutput f = c->trial.evaluateNormalised(c->grid[j]);
    double out[kPerSample], o2[kPerSample];
    if (!c->pointConstraints(f, out, &state, &attitude)) continue;
    c->flatJacobian(f, out, state, attitude, &D0);
    const Eigen::Matrix<double, kInputs, 1> grad0 = D0.transpose() * lam;
    Eigen::Matrix<double, kInputs, kInputs> G = Eigen::Matrix<double, kInputs, kInputs>::Zero();
    for (int q = 0; q < kInputs; ++q) {
      if (ShapeConstraints::affineInput(q)) continue;
      FlatOutput g = f;
      double* x = ShapeConstraints::flatInput(&g, q);
      const double h = 1e-4 * std::max(1.0, std::abs(*x));
      *x += h;
      if (!c->pointConstraints(g, o2, &other, &other_attitude)) continue;
      c->flatJacobian(g, o2, other, other_attitude, &D);
      G.col(q) = (D.transpose() * lam - grad0) / h;
    }
    // Symmetric: an affine input's row from the nonlinear inputs' columns.
    for (int q = 0; q < kInputs; ++q) {
      const bool affine_q = ShapeConstraints::affineInput(q);
      for (int p = 0; p < q; ++p) {
        const bool affine_p = ShapeConstraints::affineInput(p);
        const double v = affine_p && affine_q ? 0.0 : affine_p ? G(p, q) : affine_q ? G(q, p) : 0.5 * (G(p, q) + G(q, p));
        G(p, q) = G(q, p) = v;
      }
      if (affine_q) G(q, q) = 0.0;
    }
    const Eigen::Matrix<double, kInputs, Eigen::Dynamic> A = flatPerPoint(*c, j, T, &columns);
    const Eigen::MatrixXd local = A.transpose() * G * A;
    const int k = static_cast<int>(columns.size());
    for (int a = 0; a < k; ++a) {
      for (int b = 0; b < k; ++b) H(columns[a], columns[b]) += local(a, b);
    }
    // T's row and column: the interior points' gradient, and lambda' c, at T -+ h_T.
    Eigen::VectorXd grad_T = Eigen::VectorXd::Zero(k);
    double second = -2.0 * lam.dot(Eigen::Map<const Rows>(out));
    bool ok = true;
    for (int side = 0; side < 2 && ok; ++side) {
      const double sign = side == 0 ? 1.0 : -1.0;
      const FlatOutput fs = (side == 0 ? plus : minus).evaluateNormalised(c->grid[j]);
      if (!(ok = c->pointConstraints(fs, o2, &other, &other_attitude))) break;
      c->flatJacobian(fs, o2, other, other_attitude, &D);
      const Eigen::Matrix<double, kInputs, Eigen::Dynamic> As = flatPerPoint(*c, j, T + sign * h_T, &unused);
      grad_T += sign * (As.transpose() * (D.transpose() * lam)) / (2.0 * h_T);
      second += lam.dot(Eigen::Map<const Rows>(o2));
    }
    if (!ok) continue;
    for (int a = 0; a < k; ++a) {
      H(columns[a], 0) += grad_T[a];
      H(0, columns[a]) += grad_T[a];
    }
    H(0, 0) += second / (h_T * h_T);
  }
}

}  // namespace benchmark
}  // namespace quad_grasp_planner
