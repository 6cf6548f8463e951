// The constraints of the transfer shape optimisation (shape_optimisation.cpp) and their Jacobian;
// private to the planner core (a gtest checks the Jacobian against finite differences).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "quad_grasp_planner/flat_map.h"
#include "quad_grasp_planner/min_time_transfer.h"
#include "quad_grasp_planner/transfer.h"
#include "quad_grasp_planner/vehicle_params.h"

namespace quad_grasp_planner {
namespace detail {

using Interior = TransferTrajectory::InteriorPoints;
inline constexpr int kPerSample = 9;  // 4 upper, 4 lower rotor limits, tilt

// The samples of the constraint: per position span `per_span` uniform points, the left limit at each
// interior knot of the position and of the yaw spline (snap and yaw acceleration jump there in a C^3
// transfer), and the end.
// `breaks`: the position spans' starts and the end (non-uniform knots); empty: uniform.
inline std::vector<double> sampleGrid(int spans, int yaw_spans, int per_span, const std::vector<double>& breaks = {}) {
  std::vector<double> s;
  for (int k = 0; k < spans; ++k) {
    for (int i = 0; i < per_span; ++i) {
      s.push_back(breaks.empty() ? (k + double(i) / per_span) / spans
                                 : breaks[k] + (breaks[k + 1] - breaks[k]) * double(i) / per_span);
    }
    if (k + 1 < spans) s.push_back((breaks.empty() ? double(k + 1) / spans : breaks[k + 1]) - 1e-12);
  }
  for (int k = 1; k < yaw_spans; ++k) s.push_back(double(k) / yaw_spans - 1e-12);
  s.push_back(1.0);
  std::sort(s.begin(), s.end());
  return s;
}

// The constraints c(z) <= 0 of z = (T, P_1..P_k, psi_1..psi_j) at the samples, and their Jacobian by
// the chain rule: c depends on z only through the flat outputs at each sample, which are linear in the
// interior points (the B-spline basis: fixed in normalised time, divided by T^order), so
// dc/dP = dc/dflat * basis. dc/dflat, in the 12 inputs the forces and the tilt depend on (acceleration,
// jerk, snap, yaw and its two rates), is in closed form for the snap and the yaw acceleration (the forces
// are affine in them) and by forward differences of the flat map for the other eight; dc/dT is dc/dflat
// times the flat inputs' change with T. That is 9 flat-map calls per sample whatever the number of points.
struct ShapeConstraints {
  static constexpr int kFlatInputs = 12;
  ShapeConstraints(const VehicleParams* v, const FlatBoundary* a, const FlatBoundary* b, int k, int j, double cos_tilt)
      : vehicle(v), start(a), end(b), extra(k), extra_yaw(j), cos_max_tilt(cos_tilt) {}
  const VehicleParams* vehicle;
  const FlatBoundary *start, *end;
  int extra, extra_yaw;
  std::vector<double> grid;
  double cos_max_tilt;
  double back_off = 0.0;  // the constraints hold this far inside the limits [N]
  double rate_margin = 0.0;  // and this much more per (rad/s)^2 of roll and pitch rate [N s^2/rad^2]
  std::vector<double> span_widths;  // of the position spline's knot spans; empty: uniform knots
  TransferTrajectory::Continuity continuity = TransferTrajectory::Continuity::kC3;
  TransferTrajectory trial, perturbed;
  int iterations = 0;
  // Per sample, the s-derivatives (orders 0..4) of the position, and (0..2) of the yaw, per unit of
  // each interior point.
  std::vector<Eigen::Matrix<double, 5, Eigen::Dynamic>> position_basis;
  std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>> yaw_basis;
  // Per sample, the interior points whose basis functions are nonzero there: [first, end) of the
  // position's (orders 2..4, the ones the forces see) and of the yaw's. A B-spline's are a few.
  std::vector<std::pair<int, int>> position_support, yaw_support;

  // The rotor forces per unit of angular acceleration (the allocation is linear, times the inertia): set by
  // prepareBasis, with the bases.
  Eigen::Matrix<double, 4, 3> forces_per_w_dot = Eigen::Matrix<double, 4, 3>::Zero();

  void prepareBasis() {
    for (int k = 0; k < 3; ++k) {
      forces_per_w_dot.col(k) = vehicle->rotorForcesFromWrench(0.0, Eigen::Vector3d::Unit(k));
    }
    forces_per_w_dot = forces_per_w_dot * vehicle->inertia;
    const FlatBoundary zero;
    TransferTrajectory probe;
    position_basis.assign(grid.size(), Eigen::Matrix<double, 5, Eigen::Dynamic>::Zero(5, extra));
    yaw_basis.assign(grid.size(), Eigen::Matrix<double, 3, Eigen::Dynamic>::Zero(3, extra_yaw));
    for (int i = 0; i < std::max(extra, extra_yaw); ++i) {
      TransferTrajectory::InteriorPoints p = TransferTrajectory::InteriorPoints::Zero(extra, 3);
      TransferTrajectory::InteriorYaw y = TransferTrajectory::InteriorYaw::Zero(extra_yaw);
      if (i < extra) p(i, 0) = 1.0;
      if (i < extra_yaw) y(i) = 1.0;
      probe.create(zero, zero, 1.0, p, y, span_widths, continuity);
      for (size_t j = 0; j < grid.size(); ++j) {
        const FlatOutput f = probe.evaluateNormalised(grid[j]);
        if (i < extra) {
          position_basis[j].col(i) << f.position.x(), f.velocity.x(), f.acceleration.x(), f.jerk.x(), f.snap.x();
        }
        if (i < extra_yaw) yaw_basis[j].col(i) << f.yaw, f.yaw_rate, f.yaw_acceleration;
      }
    }
    const auto support = [](const auto& basis, int first_row) {
      int first = static_cast<int>(basis.cols()), end = 0;
      for (int i = 0; i < static_cast<int>(basis.cols()); ++i) {
        if ((basis.col(i).tail(basis.rows() - first_row).array() != 0.0).any()) {
          first = std::min(first, i);
          end = i + 1;
        }
      }
      return first < end ? std::make_pair(first, end) : std::make_pair(0, 0);
    };
    position_support.resize(grid.size());
    yaw_support.resize(grid.size());
    for (size_t j = 0; j < grid.size(); ++j) {
      position_support[j] = support(position_basis[j], 2);
      yaw_support[j] = support(yaw_basis[j], 0);
    }
  }

  void build(const double* z, double duration, TransferTrajectory* t) const {
    Interior p(extra, 3);
    for (int i = 0; i < extra; ++i) p.row(i) = Eigen::Vector3d(z[1 + 3 * i], z[2 + 3 * i], z[3 + 3 * i]).transpose();
    const TransferTrajectory::InteriorYaw yaw = Eigen::Map<const Eigen::VectorXd>(z + 1 + 3 * extra, extra_yaw);
    t->create(*start, *end, duration, p, yaw, span_widths, continuity);
  }
  void build(const double* z) { build(z, z[0], &trial); }

  // The nine constraint values at one flat output [N] (the tilt's in units of 10 N per unit of cos);
  // false at a flat-map singularity.
  bool pointConstraints(const FlatOutput& f, double* out) const {
    VehicleState state;
    return pointConstraints(f, out, &state);
  }
  bool pointConstraints(const FlatOutput& f, double* out, VehicleState* state_out) const {
    VehicleState& state = *state_out;
    if (flatToState(*vehicle, f, &state) != FlatMapStatus::kOk) {
      std::fill(out, out + kPerSample, kSingularViolation);
      return false;
    }
    const double room = back_off + rate_margin * state.omega_B.head<2>().squaredNorm();
    for (int i = 0; i < 4; ++i) {
      out[i] = state.rotor_forces[i] - vehicle->max_rotor_force + room;
      out[4 + i] = vehicle->min_rotor_force - state.rotor_forces[i] + room;
    }
    out[8] = 10.0 * (cos_max_tilt - state.R_W_B(2, 2)) + back_off;
    return true;
  }

  using FlatJacobian = Eigen::Matrix<double, kPerSample, kFlatInputs>;
  // The flat input q of f (0-2 acceleration, 3-5 jerk, 6-8 snap, 9 yaw, 10 its rate, 11 its acceleration).
  static double* flatInput(FlatOutput* f, int q) {
    return q < 3 ? &f->acceleration[q] : q < 6 ? &f->jerk[q - 3] : q < 9 ? &f->snap[q - 6]
         : q == 9 ? &f->yaw : q == 10 ? &f->yaw_rate : &f->yaw_acceleration;
  }
  static bool affineInput(int q) { return (q >= 6 && q < 9) || q == 11; }  // the snap and the yaw acceleration

  // D = dc/du at f, the nine rows against the twelve flat inputs; `out` and `state` are pointConstraints'
  // at f. The snap and the yaw acceleration enter the forces only through w_dot, linearly, and neither the
  // tilt nor the body rates (flat_map.cpp): with k = m / u1, dw_dot/ds = k (-y_B; x_B; (c1 / n) x_B) and
  // dw_dot_z / dpsi_ddot = c2 / n. Their columns in closed form; the other eight by forward differences of
  // the flat map.
  void flatJacobian(const FlatOutput& f, const double* out, const VehicleState& state, FlatJacobian* D_out) const {
    FlatJacobian& D = *D_out;
    const Eigen::Matrix3d& R = state.R_W_B;
    const Eigen::Vector3d x_c(std::cos(f.yaw), std::sin(f.yaw), 0.0), y_c(-x_c.y(), x_c.x(), 0.0);
    const double n_yaw = R.col(1).dot(y_c), c1 = y_c.dot(R.col(2)), c2 = R.col(0).dot(x_c);
    const double k = vehicle->mass / state.thrust;
    Eigen::Matrix3d w_dot_per_snap;
    w_dot_per_snap.row(0) = -k * R.col(1).transpose();
    w_dot_per_snap.row(1) = k * R.col(0).transpose();
    w_dot_per_snap.row(2) = (c1 / n_yaw) * w_dot_per_snap.row(1);
    const Eigen::Matrix<double, 4, 3> per_snap = forces_per_w_dot * w_dot_per_snap;
    const Eigen::Vector4d per_yaw_acceleration = forces_per_w_dot.col(2) * (c2 / n_yaw);
    D.block<4, 3>(0, 6) = per_snap;
    D.block<4, 3>(4, 6) = -per_snap;
    D.block<1, 3>(8, 6).setZero();
    D.block<4, 1>(0, 11) = per_yaw_acceleration;
    D.block<4, 1>(4, 11) = -per_yaw_acceleration;
    D(8, 11) = 0.0;
    for (int q = 0; q < kFlatInputs; ++q) {
      if (affineInput(q)) continue;  // in closed form above
      FlatOutput g = f;
      double* x = flatInput(&g, q);
      const double h = 1e-7 * std::max(1.0, std::abs(*x));
      *x += h;
      double ch[kPerSample];
      if (!pointConstraints(g, ch)) {
        D.col(q).setZero();
        continue;
      }
      for (int r = 0; r < kPerSample; ++r) D(r, q) = (ch[r] - out[r]) / h;
    }
  }

  // The constraint values at every sample; with grad (row-major, m x n) their Jacobian.
  void constraints(const double* z, double* c, double* grad = nullptr) {
    build(z);
    const unsigned n = 1 + 3 * extra + extra_yaw;
    const double T = z[0];
    const double h_T = 1e-7 * std::max(1.0, T);
    if (grad != nullptr) build(z, T + h_T, &perturbed);
    const double inv[5] = {1.0, 1.0 / T, 1.0 / (T * T), 1.0 / (T * T * T), 1.0 / (T * T * T * T)};
    VehicleState state;
    for (size_t j = 0; j < grid.size(); ++j) {
      double* out = c + kPerSample * j;
      const FlatOutput f = trial.evaluateNormalised(grid[j]);
      if (grad == nullptr) {
        pointConstraints(f, out, &state);
        continue;
      }
      // (every entry of the sample's rows is written below, or here at a singularity: no fill of the
      // whole Jacobian, which is megabytes with many points)
      if (!pointConstraints(f, out, &state)) {
        std::fill(grad + kPerSample * j * n, grad + kPerSample * (j + 1) * n, 0.0);
        continue;
      }
      FlatJacobian D;
      flatJacobian(f, out, state, &D);
      // dc/dT through the same D: the flat inputs' change with T at this sample (the boundary states
      // are fixed in time, so the shape changes with T too: differences of the spline, not a scaling).
      const FlatOutput ft = perturbed.evaluateNormalised(grid[j]);
      Eigen::Matrix<double, kFlatInputs, 1> flat_per_T;
      flat_per_T << (ft.acceleration - f.acceleration) / h_T, (ft.jerk - f.jerk) / h_T, (ft.snap - f.snap) / h_T,
          (ft.yaw - f.yaw) / h_T, (ft.yaw_rate - f.yaw_rate) / h_T, (ft.yaw_acceleration - f.yaw_acceleration) / h_T;
      const Eigen::Matrix<double, kPerSample, 1> per_T = D * flat_per_T;
      const auto& B = position_basis[j];
      const auto& Y = yaw_basis[j];
      const auto [p_first, p_end] = position_support[j];
      const auto [y_first, y_end] = yaw_support[j];
      for (int r = 0; r < kPerSample; ++r) {
        double* row = grad + (kPerSample * j + r) * n;
        std::fill(row, row + n, 0.0);  // the points without support here
        row[0] = per_T[r];
        for (int i = p_first; i < p_end; ++i) {
          for (int a = 0; a < 3; ++a) {
            row[1 + 3 * i + a] = D(r, a) * B(2, i) * inv[2] + D(r, 3 + a) * B(3, i) * inv[3] +
                                 D(r, 6 + a) * B(4, i) * inv[4];
          }
        }
        for (int i = y_first; i < y_end; ++i) {
          row[1 + 3 * extra + i] = D(r, 9) * Y(0, i) + D(r, 10) * Y(1, i) * inv[1] + D(r, 11) * Y(2, i) * inv[2];
        }
      }
    }
  }
};

}  // namespace detail
}  // namespace quad_grasp_planner
