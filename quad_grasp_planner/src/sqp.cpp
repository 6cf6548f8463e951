// The shaping's own SQP and its dual active-set QP: see sqp.h.
#include "sqp.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace quad_grasp_planner {
namespace detail {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// (x_i, y_i) <- (c x_i + s y_i, -s x_i + c y_i) for n pairs of two arrays that do not overlap. A large share
// of a QP's fixed cost: a warm start adds some fifty rows, each by up to n rotations of J's columns of length
// n. With AVX2 where the CPU has it (a clone chosen at load time), four pairs at a time: the same products
// and sums per element either way (FMA is a separate ISA flag, not enabled), so the same bits.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define QUAD_GRASP_AVX2_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define QUAD_GRASP_AVX2_CLONES
#endif
QUAD_GRASP_AVX2_CLONES void rotatePairs(double c, double s, double* __restrict x, double* __restrict y, int n) {
  for (int i = 0; i < n; ++i) {
    const double u = x[i], v = y[i];
    x[i] = c * u + s * v;
    y[i] = -s * u + c * v;
  }
}

// A plane rotation (c, s) taking (a, b) to (hypot(a, b), 0).
struct Rotation {
  double c = 1.0, s = 0.0;
  static Rotation zeroing(double a, double b) {
    const double h = std::sqrt(a * a + b * b);  // (no overflow at these magnitudes; hypot is slower)
    return h > 0.0 ? Rotation{a / h, b / h} : Rotation{};
  }
  void apply(double* x, double* y) const {
    const double u = *x, v = *y;
    *x = c * u + s * v;
    *y = -s * u + c * v;
  }
  // To n pairs (x_i, y_i) of two arrays that do not overlap (J's columns; vectorised).
  void apply(double* __restrict x, double* __restrict y, int n) const { rotatePairs(c, s, x, y, n); }
};

}  // namespace

RowRuns::RowRuns(const RowMajorRef& C) {
  constexpr int kGap = 4;
  const int m = static_cast<int>(C.rows()), cols = static_cast<int>(C.cols());
  first_.reserve(m + 1);
  for (int i = 0; i < m; ++i) {
    first_.push_back(static_cast<int>(begin_.size()));
    const double* row = C.row(i).data();
    for (int j = 0; j < cols;) {
      if (row[j] == 0.0) {
        ++j;
        continue;
      }
      int end = j + 1;
      for (int k = j + 1; k < cols && k - end <= kGap; ++k) {
        if (row[k] != 0.0) end = k + 1;
      }
      begin_.push_back(j);
      length_.push_back(end - j);
      j = end;
    }
  }
  first_.push_back(static_cast<int>(begin_.size()));
}

double RowRuns::dot(const RowMajorRef& C, int i, const Eigen::VectorXd& v) const {
  const double* row = C.row(i).data();
  double sum = 0.0;
  for (int r = first_[i]; r < first_[i + 1]; ++r) {
    sum += Eigen::Map<const Eigen::VectorXd>(row + begin_[r], length_[r]).dot(v.segment(begin_[r], length_[r]));
  }
  return sum;
}

double RowRuns::squaredNorm(const RowMajorRef& C, int i) const {
  const double* row = C.row(i).data();
  double sum = 0.0;
  for (int r = first_[i]; r < first_[i + 1]; ++r) {
    sum += Eigen::Map<const Eigen::VectorXd>(row + begin_[r], length_[r]).squaredNorm();
  }
  return sum;
}

void RowRuns::transposedProduct(const RowMajorRef& C, const Eigen::MatrixXd& J, int i, Eigen::VectorXd* d) const {
  const double* row = C.row(i).data();
  for (int j = 0; j < static_cast<int>(J.cols()); ++j) {
    double sum = 0.0;
    for (int r = first_[i]; r < first_[i + 1]; ++r) {
      sum += Eigen::Map<const Eigen::VectorXd>(row + begin_[r], length_[r]).dot(J.col(j).segment(begin_[r], length_[r]));
    }
    (*d)[j] = sum;
  }
}

// Goldfarb and Idnani's dual method (Math. Programming 27, 1983), in the factored form: with G = L L',
// J = L^-T, kept as J Q over the active set's rotations, and R upper triangular with J' N = [R; 0] for
// the active constraints' normals N. From the unconstrained minimum, the most violated constraint is
// added by a step that keeps the active ones satisfied and their multipliers non-negative, dropping a
// constraint whose multiplier would turn negative first; every iterate minimises over its active set.
DualQpResult solveDualQp(const Eigen::MatrixXd& G, const Eigen::VectorXd& a, const RowMajorRef& C,
                         const Eigen::VectorXd& b, const std::vector<int>& candidates, Eigen::VectorXd* x,
                         Eigen::VectorXd* multipliers, const std::vector<int>& hint, DualQpFactors* factors,
                         int pricing) {
  DualQpResult result;
  const int n = static_cast<int>(G.rows());
  const int m = static_cast<int>(C.rows());
  multipliers->setZero(m);
  DualQpFactors own;
  DualQpFactors& f = factors != nullptr ? *factors : own;
  const bool resolve = f.valid;
  f.valid = false;
  if (!resolve) {
    const Eigen::LLT<Eigen::MatrixXd> llt(G);
    if (llt.info() != Eigen::Success) return result;
    f.J = llt.matrixU().solve(Eigen::MatrixXd::Identity(n, n));  // L^-T
    f.R = Eigen::MatrixXd::Zero(n, n);
    f.active.clear();
    f.rows = RowRuns(C);
    // Violations are compared as distances (divided by the row's norm), as Powell advises.
    f.inv_norm.resize(m);
    for (int i = 0; i < m; ++i) {
      const double norm = std::sqrt(f.rows.squaredNorm(C, i));
      f.inv_norm[i] = norm > 0.0 ? 1.0 / norm : 0.0;
    }
  }
  Eigen::MatrixXd& J = f.J;
  Eigen::MatrixXd& R = f.R;
  std::vector<int>& active = f.active;
  const RowRuns& rows = f.rows;
  const Eigen::VectorXd& inv_norm = f.inv_norm;
  *x = -J * (J.transpose() * a);  // the unconstrained minimum (J J' = G^-1)
  Eigen::VectorXd u = Eigen::VectorXd::Zero(n + 1), d(n), z(n), r(n);
  std::vector<char> is_active(m, 0), in_scan(m, 0);
  for (int i : active) is_active[i] = 1;
  std::vector<int> scan;
  for (int i : candidates) {
    if (i >= 0 && i < m && !in_scan[i]) {
      in_scan[i] = 1;
      scan.push_back(i);
    }
  }
  const bool screened = !scan.empty();
  std::vector<int> priced;  // partial pricing: the candidates looked at first
  std::vector<double> priced_violation;
  const auto violation = [&](int i) { return (rows.dot(C, i, *x) - b[i]) * inv_norm[i]; };
  const double tol = 1e-10;
  const auto rotateColumns = [&](int j, int k, const Rotation& g) {
    g.apply(J.col(j).data(), J.col(k).data(), n);
  };
  // Drops the l-th active constraint (its multiplier leaves u, which has q + 1 entries in use).
  const auto drop = [&](int l) {
    const int q = static_cast<int>(active.size());
    is_active[active[l]] = 0;
    active.erase(active.begin() + l);
    for (int j = l; j < q; ++j) u[j] = u[j + 1];
    for (int j = l; j + 1 < q; ++j) R.col(j) = R.col(j + 1);
    R.col(q - 1).setZero();
    for (int j = l; j + 1 < q; ++j) {
      const Rotation g = Rotation::zeroing(R(j, j), R(j + 1, j));
      for (int k = j; k + 1 < q; ++k) g.apply(&R(j, k), &R(j + 1, k));
      R(j + 1, j) = 0.0;
      rotateColumns(j, j + 1, g);
    }
  };
  // Adds row p to the active set, given d = J' n_p: rotations of J's last n - q columns make d zero below
  // q, and R gains d's first q + 1 entries as its column q.
  const auto add = [&](int p) {
    const int q = static_cast<int>(active.size());
    for (int j = n - 1; j > q; --j) {
      const Rotation g = Rotation::zeroing(d[j - 1], d[j]);
      g.apply(&d[j - 1], &d[j]);
      rotateColumns(j - 1, j, g);
    }
    R.col(q).head(q + 1) = d.head(q + 1);
    active.push_back(p);
    is_active[p] = 1;
  };
  const int max_iterations = 10 * (n + m) + 100;
  // A warm start: the hinted rows made active as equalities at once (skipping any that depends on those
  // before it), then those whose multiplier comes out negative dropped, the most negative first, until
  // none is: the minimum over that active set with u >= 0, which is where the dual method may go on from.
  // With x = J y, the QP becomes min |y|^2 / 2 + (J'a)'y s.t. R'y_1 = b_W. A re-solve (the same G and C,
  // another b) starts the same way from the active set and factors its last solve left.
  if (!hint.empty() || resolve) {
    for (size_t k = 0; k < (resolve ? 0 : hint.size()); ++k) {
      const int p = hint[k], q = static_cast<int>(active.size());
      if (p < 0 || p >= m || is_active[p] || q == n) continue;
      rows.transposedProduct(C, J, p, &d);
      if (d.tail(n - q).norm() <= 1e-9 * C.row(p).norm()) continue;
      add(p);
    }
    for (;;) {
      const int q = static_cast<int>(active.size());
      Eigen::VectorXd bw(q);
      for (int j = 0; j < q; ++j) bw[j] = b[active[j]];
      const Eigen::VectorXd Ja = J.transpose() * a;
      const Eigen::VectorXd y1 = R.topLeftCorner(q, q).triangularView<Eigen::Upper>().transpose().solve(bw);
      *x = J.leftCols(q) * y1 - J.rightCols(n - q) * Ja.tail(n - q);
      u.head(q) = R.topLeftCorner(q, q).triangularView<Eigen::Upper>().solve(y1 + Ja.head(q));
      int l = -1;
      for (int j = 0; j < q; ++j) {
        if (u[j] < 0.0 && (l < 0 || u[j] < u[l])) l = j;
      }
      if (l < 0) break;
      drop(l);
    }
  }
  for (;;) {
    // Step 1: the most violated constraint, among the candidates, then among all rows.
    int p = -1;
    double worst = -tol;

    const auto consider = [&](int i) {
      if (is_active[i]) return;
      const double s = violation(i);
      if (s < worst) {
        worst = s;
        p = i;
      }
    };
    if (screened && pricing > 0) {
      for (int i : priced) consider(i);
      if (p < 0) {  // none of them is violated now: the most violated of every candidate, anew
        priced.clear();
        priced_violation.clear();
        for (int i : scan) {
          if (is_active[i]) continue;
          const double s = violation(i);
          if (s < -tol) {
            priced.push_back(i);
            priced_violation.push_back(s);
          }
        }
        if (static_cast<int>(priced.size()) > pricing) {
          std::vector<int> order(priced.size());
          for (size_t k = 0; k < order.size(); ++k) order[k] = static_cast<int>(k);
          std::nth_element(order.begin(), order.begin() + pricing, order.end(),
                           [&](int u, int v) { return priced_violation[u] < priced_violation[v]; });
          std::vector<int> most(pricing);
          for (int k = 0; k < pricing; ++k) most[k] = priced[order[k]];
          priced.swap(most);
        }
        for (int i : priced) consider(i);
      }
    } else if (screened) {
      for (int i : scan) consider(i);
    }
    if (p < 0) {
      ++result.full_checks;
      for (int i = 0; i < m; ++i) {
        consider(i);
        if (screened && !in_scan[i] && !is_active[i] && violation(i) < -tol) {
          in_scan[i] = 1;  // a row broken once is watched from then on
          scan.push_back(i);
        }
      }
    }
    if (p < 0) break;
    // Step 2: the step towards satisfying p.
    const auto np = C.row(p).transpose();
    int q = static_cast<int>(active.size());
    u[q] = 0.0;
    for (;;) {
      if (++result.iterations > max_iterations) {
        return result;
      }
      q = static_cast<int>(active.size());
      rows.transposedProduct(C, J, p, &d);
      z.noalias() = J.rightCols(n - q) * d.tail(n - q);
      if (q > 0) r.head(q) = R.topLeftCorner(q, q).triangularView<Eigen::Upper>().solve(d.head(q));
      double t1 = kInf;
      int l = -1;
      for (int j = 0; j < q; ++j) {
        if (r[j] > 1e-14 && u[j] / r[j] < t1) {
          t1 = u[j] / r[j];
          l = j;
        }
      }
      const double zn = rows.dot(C, p, z);
      const double t2 = zn > 1e-14 * np.squaredNorm() ? (b[p] - rows.dot(C, p, *x)) / zn : kInf;
      if (!std::isfinite(t1) && !std::isfinite(t2)) {
        return result;  // inconsistent
      }
      const double t = std::min(t1, t2);
      u.head(q) -= t * r.head(q);
      u[q] += t;
      if (!std::isfinite(t2)) {  // no primal step: the dual one frees room by dropping l
        drop(l);
        continue;
      }
      *x += t * z;
      if (t2 <= t1) {  // full step: p joins the active set
        add(p);
        break;
      }
      drop(l);
    }
  }
  for (size_t j = 0; j < active.size(); ++j) (*multipliers)[active[j]] = std::max(0.0, u[static_cast<int>(j)]);
  result.active = active;
  result.solved = true;
  f.valid = true;
  return result;
}

SqpResult minimiseLinearSqp(const std::vector<double>& g_in, int m, const SqpConstraints& constraints,
                            const std::vector<double>& lower, const std::vector<double>& upper,
                            const std::vector<double>& z0, const SqpOptions& options,
                            const std::vector<int>& active_hint, SqpWorkspace* workspace) {
  const auto started = std::chrono::steady_clock::now();
  const auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count(); };
  const int n = static_cast<int>(z0.size());
  const Eigen::Map<const Eigen::VectorXd> g(g_in.data(), n);
  SqpResult result;
  Eigen::VectorXd z = Eigen::Map<const Eigen::VectorXd>(z0.data(), n);
  for (int k = 0; k < n; ++k) z[k] = std::clamp(z[k], lower[k], upper[k]);
  Eigen::VectorXd c(m), c_trial(m);
  SqpWorkspace own;
  SqpWorkspace& ws = workspace != nullptr ? *workspace : own;
  ws.jacobian.resize(static_cast<size_t>(m) * n);
  ws.jacobian_new.resize(static_cast<size_t>(m) * n);
  using Matrix = Eigen::Map<RowMajorMatrix>;
  Matrix jac(ws.jacobian.data(), m, n), jac_new(ws.jacobian_new.data(), m, n);
  const auto evaluate = [&](const Eigen::VectorXd& at, Eigen::VectorXd* values, Matrix* jacobian) {
    ++result.evaluations;
    constraints(at.data(), values->data(), jacobian != nullptr ? jacobian->data() : nullptr);
  };
  const auto l1Violation = [&](const Eigen::VectorXd& values) { return values.cwiseMax(0.0).sum(); };
  const auto largest = [&](const Eigen::VectorXd& values) { return m > 0 ? values.maxCoeff() : -kInf; };
  evaluate(z, &c, &jac);

  // The QP's variables are (d, e): the step and one elastic variable e >= 0 by which every linearised
  // constraint may be broken, at a cost kElastic per unit (and kElastic^2 e^2 / 2, which keeps G definite
  // and the unconstrained minimum, where the dual method starts, at e = -1 / kElastic: near the answer). A
  // consistent linearisation gives e = 0 whenever its multipliers sum to less than kElastic.
  constexpr double kElastic = 1e3;
  // Both bounds of every variable: the trust region |d_k| <= radius within the bounds.
  std::vector<int> bound_rows;  // (variable, +1 lower / -1 upper)
  for (int k = 0; k < n; ++k) {
    bound_rows.push_back(k + 1);
    bound_rows.push_back(-(k + 1));
  }
  double radius = options.trust_radius > 0.0 ? options.trust_radius : kInf;
  const int rows = m + 1 + static_cast<int>(bound_rows.size());
  ws.rows.resize(static_cast<size_t>(rows) * (n + 1));
  Matrix C(ws.rows.data(), rows, n + 1);  // every row is written below, each iteration
  Eigen::VectorXd b(rows), x(n + 1), multipliers(rows), a = Eigen::VectorXd::Zero(n + 1);
  a.head(n) = g;
  a[n] = kElastic;
  Eigen::MatrixXd B = Eigen::MatrixXd::Identity(n, n), G = Eigen::MatrixXd::Identity(n + 1, n + 1);
  G(n, n) = kElastic * kElastic;
  std::vector<int> candidates, active = active_hint;  // the last QP's active set starts the next one
  DualQpFactors factors;                 // and its factors the second-order correction's
  double best = kInf;
  std::vector<double> recent;  // g'z of the last accepted steps
  const auto keepIfBest = [&] {
    if (largest(c) <= options.feasibility && g.dot(z) < best) {
      best = g.dot(z);
      result.z.assign(z.data(), z.data() + n);
      result.feasible = true;
    }
  };
  keepIfBest();
  bool reset = false;  // B was just reset to I after a failed line search
  result.status = "iteration limit";
  for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
    if (elapsed() > options.max_time) {
      result.status = "time limit";
      break;
    }
    ++result.iterations;
    // The QP: c + J d <= e, e >= 0, lower <= z + d <= upper, as C [d; e] >= b.
    C.topLeftCorner(m, n) = -jac;
    C.block(0, n, m, 1).setOnes();
    b.head(m) = c;
    C.row(m).setZero();
    C(m, n) = 1.0;
    b[m] = 0.0;
    candidates.clear();
    for (int i = 0; i < m; ++i) {
      if (c[i] > -options.screen) candidates.push_back(i);
    }
    for (int i = m; i < rows; ++i) candidates.push_back(i);
    for (size_t j = 0; j < bound_rows.size(); ++j) {
      const int row = m + 1 + static_cast<int>(j), k = std::abs(bound_rows[j]) - 1;
      C.row(row).setZero();
      if (bound_rows[j] > 0) {
        C(row, k) = 1.0;
        b[row] = std::max(lower[k] - z[k], -radius);
      } else {
        C(row, k) = -1.0;
        b[row] = std::max(z[k] - upper[k], -radius);
      }
    }
    // BFGS keeps B definite in exact arithmetic only: where rounding has lost that, a little more of the
    // identity each time (at worst B is reset below, when the QP fails).
    B = 0.5 * (B + B.transpose()).eval();
    for (double shift = 1e-10 * B.diagonal().cwiseAbs().maxCoeff(); B.llt().info() != Eigen::Success && shift < 1e3;
         shift *= 100.0) {
      B.diagonal().array() += shift;
    }
    G.topLeftCorner(n, n) = B;
    factors.valid = false;
    const DualQpResult qp = solveDualQp(G, a, C, b, candidates, &x, &multipliers, active, &factors, options.pricing);
    active = qp.active;
    if (!qp.solved) {
      result.status = "QP failed";
      if (reset) break;
      B.setIdentity();
      reset = true;
      continue;
    }
    const Eigen::VectorXd step = x.head(n);
    bool small = true;
    for (int k = 0; k < n; ++k) small = small && std::abs(step[k]) <= options.xtol_rel * std::max(1.0, std::abs(z[k]));
    if (small && x[n] <= options.feasibility) {
      result.status = "converged";
      break;
    }
    if (options.predicted_rel > 0.0 && x[n] <= options.feasibility && largest(c) <= options.feasibility &&
        -g.dot(step) <= options.predicted_rel * std::max(1.0, std::abs(g.dot(z)))) {
      result.status = "converged (predicted gain)";
      break;
    }
    // L1 exact penalty, its weight above every multiplier; the predicted decrease from the QP's model.
    const Eigen::VectorXd lambda = multipliers.head(m);
    const double violation = l1Violation(c);
    const double linearised = (c + jac * step).cwiseMax(0.0).sum();
    // The weight also makes the step a descent of the merit by at least a share of the model's decrease
    // (Nocedal and Wright, 18.36): a step that restores feasibility at a cost in T is then taken.
    // It is set afresh each iteration: a weight raised by one elastic QP (whose multipliers are of the
    // order of kElastic) would hold every later step to a feasibility it already has.
    const bool elastic = x[n] > options.feasibility;
    double penalty = 1.1 * std::max(0.0, largest(lambda)) + 1e-6;  // of the L1 merit
    if (violation - linearised > 1e-12) {
      penalty = std::max(penalty, (g.dot(step) + 0.5 * step.dot(B * step)) / (0.7 * (violation - linearised)));
    }
    const double merit = g.dot(z) + penalty * violation;
    const double slope = std::min(g.dot(step) - penalty * (violation - linearised), -1e-12);
    double alpha = 1.0;
    bool accepted = false;
    Eigen::VectorXd trial(n);
    const auto clampToBounds = [&](Eigen::VectorXd* v) {
      for (int k = 0; k < n; ++k) (*v)[k] = std::clamp((*v)[k], lower[k], upper[k]);
    };
    const auto acceptable = [&](double a) {
      return c_trial.allFinite() && g.dot(trial) + penalty * l1Violation(c_trial) <= merit + 1e-4 * a * slope;
    };
    for (int k = 0; k < 12; ++k, alpha *= 0.5) {
      trial = z + alpha * step;
      clampToBounds(&trial);
      evaluate(trial, &c_trial, nullptr);
      if ((accepted = acceptable(alpha))) break;
      if (k > 0) continue;
      // The full step refused, typically where the constraints curve (the Maratos effect: a step along
      // the active ones breaks them to second order): a second-order correction, the same QP with the
      // constraint values the step met, c(z + d) - J d, in place of c(z).
      if (!c_trial.allFinite()) continue;
      b.head(m) = c_trial - jac * step;
      Eigen::VectorXd x_soc(n + 1), multipliers_soc(rows);
      if (!solveDualQp(G, a, C, b, candidates, &x_soc, &multipliers_soc, {}, &factors, options.pricing).solved) continue;
      trial = z + x_soc.head(n);
      clampToBounds(&trial);
      evaluate(trial, &c_trial, nullptr);
      if ((accepted = acceptable(1.0))) break;
    }
    if (!accepted) {
      result.status = "line search failed";
      if (reset) break;
      B.setIdentity();
      reset = true;
      continue;
    }
    reset = false;
    // The trust region follows the line search: the length that was taken (a full step at the radius
    // lets it grow).
    if (options.trust_radius > 0.0) {
      const double taken = (trial - z).cwiseAbs().maxCoeff();
      if (alpha >= 1.0) {
        if (taken >= 0.9 * radius) radius *= 2.0;
      } else {
        radius = std::max(taken, 1e-3 * options.trust_radius);
      }
    }
    evaluate(trial, &c, &jac_new);
    // Damped BFGS (Powell) on the Lagrangian's gradient: the objective is linear, so only J' lambda.
    const Eigen::VectorXd s = trial - z;
    Eigen::VectorXd y = jac_new.transpose() * lambda - jac.transpose() * lambda;
    const Eigen::VectorXd Bs = B * s;
    const double sBs = s.dot(Bs), sy = s.dot(y);
    if (sBs > 1e-300 && !elastic) {  // (an elastic QP's multipliers are not the problem's)
      if (sy < 0.2 * sBs) {
        const double theta = 0.8 * sBs / (sBs - sy);
        y = theta * y + (1.0 - theta) * Bs;
      }
      const double sy_damped = s.dot(y);
      if (sy_damped > 1e-300) B += y * y.transpose() / sy_damped - Bs * Bs.transpose() / sBs;
    }
    z = trial;
    // (the two buffers trade places: a Map is pointed elsewhere by placement new, as Eigen documents)
    double* const taken = jac_new.data();
    new (&jac_new) Matrix(jac.data(), m, n);
    new (&jac) Matrix(taken, m, n);
    keepIfBest();
    // Sliding along the active constraints with g'z standing still (short steps where the constraints
    // curve): a local optimum as far as g'z can tell, once feasible and the last stall_window steps
    // gained less than ftol_rel each.
    const size_t window = static_cast<size_t>(std::max(1, options.stall_window));
    recent.push_back(g.dot(z));
    if (recent.size() > window + 1) recent.erase(recent.begin());
    if (recent.size() == window + 1 && largest(c) <= options.feasibility &&
        recent.front() - recent.back() <= window * options.ftol_rel * std::max(1.0, std::abs(recent.back()))) {
      result.status = "converged (objective)";
      break;
    }
  }
  // The last iterate when it is feasible (it is the converged one; an earlier one may be lower only by
  // lying outside by less than the tolerance), else the best feasible one, else the last.
  if (largest(c) <= options.feasibility || !result.feasible) {
    result.feasible = largest(c) <= options.feasibility;
    result.z.assign(z.data(), z.data() + n);
  }
  result.active = active;
  return result;
}

}  // namespace detail
}  // namespace quad_grasp_planner
