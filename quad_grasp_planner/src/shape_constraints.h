// The constraints of the transfer shape optimisation (shape_optimisation.cpp) and their Jacobian;
// private to the planner core (a gtest checks the Jacobian against finite differences).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <functional>
#include <utility>
#include <vector>

#include "fork_join.h"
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
// `forces_step` false (a C^4 transfer: snap and yaw acceleration, hence the forces, are continuous): no left
// limits. A position knot's would repeat the sample at the knot itself, the same constraint rows twice
// (degenerate rows for the QP, and a third more samples at 3 a span); a yaw knot is sampled at the knot,
// once where a position sample already sits there.
inline std::vector<double> sampleGrid(int spans, int yaw_spans, int per_span, const std::vector<double>& breaks = {},
                                      bool forces_step = true) {
  const double left = forces_step ? 1e-12 : 0.0;  // before a knot, or at it
  std::vector<double> s;
  for (int k = 0; k < spans; ++k) {
    for (int i = 0; i < per_span; ++i) {
      s.push_back(breaks.empty() ? (k + double(i) / per_span) / spans
                                 : breaks[k] + (breaks[k + 1] - breaks[k]) * double(i) / per_span);
    }
    if (k + 1 < spans && forces_step) s.push_back((breaks.empty() ? double(k + 1) / spans : breaks[k + 1]) - left);
  }
  for (int k = 1; k < yaw_spans; ++k) s.push_back(double(k) / yaw_spans - left);
  s.push_back(1.0);
  std::sort(s.begin(), s.end());
  if (!forces_step) {
    s.erase(std::unique(s.begin(), s.end(), [](double a, double b) { return b - a < 1e-9; }), s.end());
  }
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
  // The rotors' first-order lag tau [s]; > 0: the rotor rows bound the command that makes the planned forces
  // through it, F + tau dF/dt, not F (the forces, that command low-passed, then keep the limits too). dF/dt is
  // the forward difference over lag_step of normalised time (backward at the end): a second sample each,
  // which doubles the flat-map calls of every evaluation.
  double motor_lag = 0.0;
  double lag_step = 0.0;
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
  // With motor_lag: the same at the second sample of each, grid[j] + lag_shift[j].
  std::vector<double> lag_shift;
  std::vector<Eigen::Matrix<double, 5, Eigen::Dynamic>> lag_position_basis;
  std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>> lag_yaw_basis;
  std::vector<std::pair<int, int>> lag_position_support, lag_yaw_support;

  // The rotor forces per unit of angular acceleration (the allocation is linear, times the inertia): set by
  // prepareBasis, with the bases.
  Eigen::Matrix<double, 4, 3> forces_per_w_dot = Eigen::Matrix<double, 4, 3>::Zero();

  void prepareBasis() {
    for (int k = 0; k < 3; ++k) {
      forces_per_w_dot.col(k) = vehicle->rotorForcesFromWrench(0.0, Eigen::Vector3d::Unit(k));
    }
    forces_per_w_dot = forces_per_w_dot * vehicle->inertia;
    basisAt(grid, &position_basis, &yaw_basis, &position_support, &yaw_support);
    lag_shift.clear();
    if (motor_lag <= 0.0) return;
    std::vector<double> shifted(grid.size());
    for (size_t j = 0; j < grid.size(); ++j) {
      lag_shift.push_back(grid[j] + lag_step <= 1.0 ? lag_step : -lag_step);
      shifted[j] = grid[j] + lag_shift[j];
    }
    basisAt(shifted, &lag_position_basis, &lag_yaw_basis, &lag_position_support, &lag_yaw_support);
  }
  void basisAt(const std::vector<double>& at, std::vector<Eigen::Matrix<double, 5, Eigen::Dynamic>>* position_out,
               std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>>* yaw_out,
               std::vector<std::pair<int, int>>* position_support_out,
               std::vector<std::pair<int, int>>* yaw_support_out) const {
    auto& position = *position_out;
    auto& yaw_basis_at = *yaw_out;
    const FlatBoundary zero;
    TransferTrajectory probe;
    position.assign(at.size(), Eigen::Matrix<double, 5, Eigen::Dynamic>::Zero(5, extra));
    yaw_basis_at.assign(at.size(), Eigen::Matrix<double, 3, Eigen::Dynamic>::Zero(3, extra_yaw));
    for (int i = 0; i < std::max(extra, extra_yaw); ++i) {
      TransferTrajectory::InteriorPoints p = TransferTrajectory::InteriorPoints::Zero(extra, 3);
      TransferTrajectory::InteriorYaw y = TransferTrajectory::InteriorYaw::Zero(extra_yaw);
      if (i < extra) p(i, 0) = 1.0;
      if (i < extra_yaw) y(i) = 1.0;
      probe.create(zero, zero, 1.0, p, y, span_widths, continuity);
      for (size_t j = 0; j < at.size(); ++j) {
        const FlatOutput f = probe.evaluateNormalised(at[j]);
        if (i < extra) {
          position[j].col(i) << f.position.x(), f.velocity.x(), f.acceleration.x(), f.jerk.x(), f.snap.x();
        }
        if (i < extra_yaw) yaw_basis_at[j].col(i) << f.yaw, f.yaw_rate, f.yaw_acceleration;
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
    position_support_out->resize(at.size());
    yaw_support_out->resize(at.size());
    for (size_t j = 0; j < at.size(); ++j) {
      (*position_support_out)[j] = support(position[j], 2);
      (*yaw_support_out)[j] = support(yaw_basis_at[j], 0);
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
  // With `attitude`, also the flat map's first stage (for flatJacobian).
  bool pointConstraints(const FlatOutput& f, double* out, VehicleState* state_out,
                        FlatAttitude* attitude = nullptr) const {
    VehicleState& state = *state_out;
    if (flatToState(*vehicle, f, &state, attitude) != FlatMapStatus::kOk) {
      std::fill(out, out + kPerSample, kSingularViolation);
      return false;
    }
    stateConstraints(state, out);
    return true;
  }
  void stateConstraints(const VehicleState& state, double* out) const {
    const double room = back_off + rate_margin * state.omega_B.head<2>().squaredNorm();
    for (int i = 0; i < 4; ++i) {
      out[i] = state.rotor_forces[i] - vehicle->max_rotor_force + room;
      out[4 + i] = vehicle->min_rotor_force - state.rotor_forces[i] + room;
    }
    out[8] = 10.0 * (cos_max_tilt - state.R_W_B(2, 2)) + back_off;
  }

  using FlatJacobian = Eigen::Matrix<double, kPerSample, kFlatInputs>;
  // The flat input q of f (0-2 acceleration, 3-5 jerk, 6-8 snap, 9 yaw, 10 its rate, 11 its acceleration).
  static double* flatInput(FlatOutput* f, int q) {
    return q < 3 ? &f->acceleration[q] : q < 6 ? &f->jerk[q - 3] : q < 9 ? &f->snap[q - 6]
         : q == 9 ? &f->yaw : q == 10 ? &f->yaw_rate : &f->yaw_acceleration;
  }
  static bool affineInput(int q) { return (q >= 6 && q < 9) || q == 11; }  // the snap and the yaw acceleration

  // D = dc/du at f, the nine rows against the twelve flat inputs; `out`, `state` and `attitude` are
  // pointConstraints' at f. The snap and the yaw acceleration enter the forces only through w_dot, linearly,
  // and neither the tilt nor the body rates (flat_map.cpp): with k = m / u1, dw_dot/ds = k (-y_B; x_B;
  // (c1 / n) x_B) and dw_dot_z / dpsi_ddot = c2 / n. Their columns in closed form; the other eight by forward
  // differences of the flat map, in its two stages: the jerk's and the yaw rate's keep f's attitude, the
  // acceleration's its yaw's sine and cosine (the same bits as the whole map, in less time).
  void flatJacobian(const FlatOutput& f, const double* out, const VehicleState& state, const FlatAttitude& attitude,
                    FlatJacobian* D_out) const {
    FlatJacobian& D = *D_out;
    const Eigen::Matrix3d& R = state.R_W_B;
    const double k = vehicle->mass / state.thrust;
    Eigen::Matrix3d w_dot_per_snap;
    w_dot_per_snap.row(0) = -k * R.col(1).transpose();
    w_dot_per_snap.row(1) = k * R.col(0).transpose();
    w_dot_per_snap.row(2) = (attitude.c1 / attitude.n) * w_dot_per_snap.row(1);
    const Eigen::Matrix<double, 4, 3> per_snap = forces_per_w_dot * w_dot_per_snap;
    const Eigen::Vector4d per_yaw_acceleration = forces_per_w_dot.col(2) * (attitude.c2 / attitude.n);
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
      VehicleState perturbed_state;
      bool ok = true;
      if (q == 9) {  // the yaw: the whole map
        ok = pointConstraints(g, ch, &perturbed_state);
      } else if (q < 3) {  // the acceleration: a new attitude at the same yaw
        FlatAttitude a;
        ok = flatAttitude(*vehicle, g.acceleration, attitude.cos_yaw, attitude.sin_yaw, &a) == FlatMapStatus::kOk;
        if (ok) flatStateFromAttitude(*vehicle, a, g, &perturbed_state);
      } else {  // the jerk and the yaw rate
        flatStateFromAttitude(*vehicle, attitude, g, &perturbed_state);
      }
      if (!ok) {
        D.col(q).setZero();
        continue;
      }
      if (q != 9) stateConstraints(perturbed_state, ch);
      for (int r = 0; r < kPerSample; ++r) D(r, q) = (ch[r] - out[r]) / h;
    }
  }

  // The nine rows at normalised time s of the trial (with motor_lag the rotor rows bound the command, from
  // a second evaluation lag_step away); false at a flat-map singularity.
  bool valuesAt(double s, double* out) const {
    if (!pointConstraints(trial.evaluateNormalised(s), out)) return false;
    if (motor_lag <= 0.0) return true;
    const double shift = s + lag_step <= 1.0 ? lag_step : -lag_step;
    double other[kPerSample];
    if (!pointConstraints(trial.evaluateNormalised(s + shift), other)) return false;
    combineLag(shift, trial.duration(), other, out);
    return true;
  }
  // Rotor rows r of `out` (at s) become r + kappa (other_r - r), kappa = tau / (shift T): F + tau dF/dt.
  void combineLag(double shift, double T, const double* other, double* out) const {
    const double kappa = motor_lag / (shift * T);
    for (int r = 0; r < 8; ++r) out[r] += kappa * (other[r] - out[r]);
  }

  // The constraint values at every sample; with grad (row-major, m x n) their Jacobian. With `fork`, the
  // Jacobian's second half of the samples on its worker meanwhile (values alone take less than a hand-over).
  void constraints(const double* z, double* c, double* grad = nullptr) {
    build(z);
    const double T = z[0];
    const double h_T = 1e-7 * std::max(1.0, T);
    if (grad != nullptr) build(z, T + h_T, &perturbed);
    const size_t samples = grid.size();
    if (fork == nullptr || grad == nullptr || samples < 2) {
      constraintsAt(0, samples, T, h_T, c, grad, &lag_rows[0]);
      return;
    }
    const size_t half = samples / 2;
    const std::function<void(int)> part = [&](int k) {
      constraintsAt(k == 0 ? 0 : half, k == 0 ? half : samples, T, h_T, c, grad, &lag_rows[k]);
    };
    fork->run(part);
  }
  ForkJoin* fork = nullptr;  // not owned

 private:
  std::vector<double> lag_rows[2];  // the second samples' Jacobian rows, one buffer per half

  // Samples [first, end) of constraints(), the trial (and with grad the perturbed one) built.
  void constraintsAt(size_t first, size_t end, double T, double h_T, double* c, double* grad,
                     std::vector<double>* lag_buffer) const {
    const unsigned n = 1 + 3 * extra + extra_yaw;
    const bool lag = motor_lag > 0.0;
    if (lag && grad != nullptr) lag_buffer->resize(static_cast<size_t>(kPerSample) * n);
    for (size_t j = first; j < end; ++j) {
      double* out = c + kPerSample * j;
      double* rows = grad != nullptr ? grad + kPerSample * j * n : nullptr;
      sampleRows(grid[j], position_basis[j], yaw_basis[j], position_support[j], yaw_support[j], T, h_T, n, out, rows);
      if (!lag) continue;
      double other[kPerSample];
      const double shift = lag_shift[j];
      sampleRows(grid[j] + shift, lag_position_basis[j], lag_yaw_basis[j], lag_position_support[j], lag_yaw_support[j],
                 T, h_T, n, other, rows != nullptr ? lag_buffer->data() : nullptr);
      if (rows != nullptr) {
        // d/dz of r + kappa (o - r): (1 - kappa) dr + kappa do, and dkappa/dT (o - r) = -kappa / T (o - r).
        const double kappa = motor_lag / (shift * T);
        for (int r = 0; r < 8; ++r) {
          double* row = rows + r * n;
          const double* o = lag_buffer->data() + r * n;
          for (unsigned i = 0; i < n; ++i) row[i] += kappa * (o[i] - row[i]);
          row[0] -= kappa / T * (other[r] - out[r]);
        }
      }
      combineLag(shift, T, other, out);
    }
  }


  // One sample's nine rows at normalised time s and, with `rows` (kPerSample x n, row-major), their Jacobian.
  void sampleRows(double s, const Eigen::Matrix<double, 5, Eigen::Dynamic>& B, const Eigen::Matrix<double, 3, Eigen::Dynamic>& Y,
                  std::pair<int, int> p_support, std::pair<int, int> y_support, double T, double h_T, unsigned n,
                  double* out, double* rows) const {
    const double inv[5] = {1.0, 1.0 / T, 1.0 / (T * T), 1.0 / (T * T * T), 1.0 / (T * T * T * T)};
    VehicleState state;
    const FlatOutput f = trial.evaluateNormalised(s);
    if (rows == nullptr) {
      pointConstraints(f, out, &state);
      return;
    }
    // (every entry of the sample's rows is written below, or here at a singularity: no fill of the
    // whole Jacobian, which is megabytes with many points)
    FlatAttitude attitude;
    if (!pointConstraints(f, out, &state, &attitude)) {
      std::fill(rows, rows + kPerSample * n, 0.0);
      return;
    }
    FlatJacobian D;
    flatJacobian(f, out, state, attitude, &D);
    // dc/dT through the same D: the flat inputs' change with T at this sample (the boundary states
    // are fixed in time, so the shape changes with T too: differences of the spline, not a scaling).
    const FlatOutput ft = perturbed.evaluateNormalised(s);
    Eigen::Matrix<double, kFlatInputs, 1> flat_per_T;
    flat_per_T << (ft.acceleration - f.acceleration) / h_T, (ft.jerk - f.jerk) / h_T, (ft.snap - f.snap) / h_T,
        (ft.yaw - f.yaw) / h_T, (ft.yaw_rate - f.yaw_rate) / h_T, (ft.yaw_acceleration - f.yaw_acceleration) / h_T;
    const Eigen::Matrix<double, kPerSample, 1> per_T = D * flat_per_T;
    const auto [p_first, p_end] = p_support;
    const auto [y_first, y_end] = y_support;
    for (int r = 0; r < kPerSample; ++r) {
      double* row = rows + r * n;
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
};

}  // namespace detail
}  // namespace quad_grasp_planner
