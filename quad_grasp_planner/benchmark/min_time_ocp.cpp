// Direct multiple shooting of the minimum-time problem with IPOPT: see min_time_ocp.h.
#include "min_time_ocp.h"

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <unsupported/Eigen/AutoDiff>

#include "quad_grasp_planner/flat_map.h"

namespace quad_grasp_planner {
namespace optimality {
namespace {

constexpr int kInputs = 4;
constexpr double kInfinity = 2e19;  // IPOPT's default bound for "none"

struct Model {
  VehicleParams vehicle;
  Eigen::Matrix3d J_inv = Eigen::Matrix3d::Identity();
  double motor_time_constant = 0.0;
  bool lag() const { return motor_time_constant > 0.0; }
  int states() const { return lag() ? 17 : 13; }
};

Model modelOf(const VehicleParams& v, double motor_time_constant) {
  return Model{v, v.inertia.inverse(), motor_time_constant};
}

// x: p(0-2) v(3-5) q(6-9: w x y z) w(10-12) [F(13-16) with lag]; u: rotor forces (commanded with lag).
// The quaternion need not be unit: z_B is normalised by |q|^2.
template <class S>
void derivative(const Model& m, const S* x, const S* u, S* dx) {
  const S* F = m.lag() ? x + 13 : u;
  const S u1 = F[0] + F[1] + F[2] + F[3];
  const double l = m.vehicle.arm_length, c = m.vehicle.drag_to_thrust;
  const S tau[3] = {l * (F[1] - F[3]), l * (F[2] - F[0]), c * (F[0] - F[1] + F[2] - F[3])};
  const S &qw = x[6], &qx = x[7], &qy = x[8], &qz = x[9];
  const S n2 = qw * qw + qx * qx + qy * qy + qz * qz;
  const S z_B[3] = {2.0 * (qx * qz + qw * qy) / n2, 2.0 * (qy * qz - qw * qx) / n2,
                    (qw * qw - qx * qx - qy * qy + qz * qz) / n2};
  for (int i = 0; i < 3; ++i) {
    dx[i] = x[3 + i];
    dx[3 + i] = u1 / m.vehicle.mass * z_B[i];
  }
  dx[5] = dx[5] - m.vehicle.gravity;
  const S &wx = x[10], &wy = x[11], &wz = x[12];
  dx[6] = -0.5 * (qx * wx + qy * wy + qz * wz);
  dx[7] = 0.5 * (qw * wx + qy * wz - qz * wy);
  dx[8] = 0.5 * (qw * wy + qz * wx - qx * wz);
  dx[9] = 0.5 * (qw * wz + qx * wy - qy * wx);
  S Jw[3];
  const Eigen::Matrix3d& J = m.vehicle.inertia;
  for (int i = 0; i < 3; ++i) Jw[i] = J(i, 0) * wx + J(i, 1) * wy + J(i, 2) * wz;
  const S rhs[3] = {tau[0] - (wy * Jw[2] - wz * Jw[1]), tau[1] - (wz * Jw[0] - wx * Jw[2]),
                    tau[2] - (wx * Jw[1] - wy * Jw[0])};
  for (int i = 0; i < 3; ++i) dx[10 + i] = m.J_inv(i, 0) * rhs[0] + m.J_inv(i, 1) * rhs[1] + m.J_inv(i, 2) * rhs[2];
  if (m.lag()) {
    for (int i = 0; i < 4; ++i) dx[13 + i] = (u[i] - x[13 + i]) / m.motor_time_constant;
  }
}

// `steps` RK4 steps of h from x (in place), input held.
template <class S>
void rk4(const Model& m, S* x, const S* u, const S& h, int steps) {
  const int n = m.states();
  S k1[17], k2[17], k3[17], k4[17], tmp[17];
  for (int s = 0; s < steps; ++s) {
    derivative(m, x, u, k1);
    for (int i = 0; i < n; ++i) tmp[i] = x[i] + 0.5 * h * k1[i];
    derivative(m, tmp, u, k2);
    for (int i = 0; i < n; ++i) tmp[i] = x[i] + 0.5 * h * k2[i];
    derivative(m, tmp, u, k3);
    for (int i = 0; i < n; ++i) tmp[i] = x[i] + h * k3[i];
    derivative(m, tmp, u, k4);
    for (int i = 0; i < n; ++i) x[i] = x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
  }
}

void pack(const BodyState& s, bool lag, double* x) {
  for (int i = 0; i < 3; ++i) {
    x[i] = s.position[i];
    x[3 + i] = s.velocity[i];
    x[10 + i] = s.omega_B[i];
  }
  x[6] = s.attitude.w();
  x[7] = s.attitude.x();
  x[8] = s.attitude.y();
  x[9] = s.attitude.z();
  if (lag) {
    for (int i = 0; i < 4; ++i) x[13 + i] = s.rotor_forces[i];
  }
}

BodyState unpack(const double* x, bool lag) {
  BodyState s;
  s.position = Eigen::Vector3d(x[0], x[1], x[2]);
  s.velocity = Eigen::Vector3d(x[3], x[4], x[5]);
  s.attitude = Eigen::Quaterniond(x[6], x[7], x[8], x[9]);
  s.omega_B = Eigen::Vector3d(x[10], x[11], x[12]);
  if (lag) s.rotor_forces = Eigen::Vector4d(x[13], x[14], x[15], x[16]);
  return s;
}

// One shooting interval (T / N in `substeps` RK4 steps) from x with input u; with `jacobian`, also
// d(x_next) / d(x, u, T) by forward-mode automatic differentiation.
Eigen::VectorXd shootInterval(const Model& m, const Eigen::VectorXd& x, const Eigen::Vector4d& u, double T,
                              int intervals, int substeps, Eigen::MatrixXd* jacobian) {
  const int nx = m.states();
  if (jacobian == nullptr) {
    double next[17];
    std::copy(x.data(), x.data() + nx, next);
    rk4(m, next, u.data(), T / (intervals * substeps), substeps);
    return Eigen::Map<Eigen::VectorXd>(next, nx);
  }
  // Derivative vectors of at most 22 entries (17 states, 4 inputs, T), kept off the heap.
  using AD = Eigen::AutoDiffScalar<Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 22, 1>>;
  const int nd = nx + kInputs + 1;  // d/d(x, u, T)
  AD xs[17], us[kInputs];
  for (int i = 0; i < nx; ++i) xs[i] = AD(x[i], nd, i);
  for (int j = 0; j < kInputs; ++j) us[j] = AD(u[j], nd, nx + j);
  const AD h = AD(T, nd, nx + kInputs) / double(intervals * substeps);
  rk4(m, xs, us, h, substeps);
  Eigen::VectorXd next(nx);
  jacobian->setZero(nx, nd);
  for (int i = 0; i < nx; ++i) {
    next[i] = xs[i].value();
    const auto& d = xs[i].derivatives();
    if (d.size() == nd) jacobian->row(i) = d.transpose();
  }
  return next;
}

class MinTimeNlp : public Ipopt::TNLP {
 public:
  MinTimeNlp(const Model& model, const VehicleParams& vehicle, const BodyState& start, const BodyState& end,
             const OcpGuess& guess, const OcpOptions& options, OcpSolution* solution)
      : m_(model), vehicle_(vehicle), start_(start), end_(end), guess_(guess), options_(options),
        solution_(*solution), N_(options.intervals), nx_(model.states()),
        tilted_(options.max_tilt < M_PI), rated_(options.rate_margin > 0.0) {}

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_jac_g, Ipopt::Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = 1 + (N_ + 1) * nx_ + N_ * kInputs;
    m = rateRow() + rateRows();
    nnz_jac_g = N_ * (nx_ * (1 + nx_ + kInputs) + nx_) + (tilted_ ? 4 * (N_ - 1) : 0) + 16 + 3 * rateRows();
    // Lower triangle of each interval's dense block over (T, x_k, u_k) (T shared: IPOPT sums the
    // repeated (0, 0) and (T, .) entries), and of each tilt constraint's 4x4 block over q_k.
    const int nz = 1 + nx_ + kInputs;
    nnz_h_lag = N_ * nz * (nz + 1) / 2 + (tilted_ ? 10 * (N_ - 1) : 0) + (N_ - 1) * 3 * kInputs + (rated_ ? 2 * (N_ - 1) : 0);
    index_style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* x_l, Ipopt::Number* x_u, Ipopt::Index m, Ipopt::Number* g_l,
                       Ipopt::Number* g_u) override {
    x_l[0] = options_.min_duration;
    x_u[0] = options_.max_duration;
    const double lo[17] = {-1e4, -1e4, -1e4, -1e3, -1e3, -1e3, -2, -2, -2, -2, -300, -300, -300,
                           vehicle_.min_rotor_force, vehicle_.min_rotor_force, vehicle_.min_rotor_force,
                           vehicle_.min_rotor_force};
    for (int k = 0; k <= N_; ++k) {
      for (int i = 0; i < nx_; ++i) {
        const double bound = i >= 13 ? vehicle_.max_rotor_force : -lo[i];
        x_l[state(k) + i] = lo[i];
        x_u[state(k) + i] = bound;
      }
    }
    double fixed[17];
    pack(start_, m_.lag(), fixed);
    for (int i = 0; i < nx_; ++i) x_l[state(0) + i] = x_u[state(0) + i] = fixed[i];
    // The end attitude is three constraints on the end node's quaternion (below), not four fixed
    // components: RK4 does not keep |q| = 1 exactly, and a fixed norm would be a constraint nothing
    // controls (the interior point method then fails to converge).
    pack(end_, m_.lag(), fixed);
    for (int i = 0; i < nx_; ++i) {
      if (i >= 6 && i < 10) continue;
      x_l[state(N_) + i] = x_u[state(N_) + i] = fixed[i];
    }
    for (int k = 0; k < N_; ++k) {
      for (int j = 0; j < kInputs; ++j) {
        x_l[input(k) + j] = vehicle_.min_rotor_force;
        x_u[input(k) + j] = vehicle_.max_rotor_force;
      }
    }
    for (int r = 0; r < N_ * nx_; ++r) g_l[r] = g_u[r] = 0.0;
    for (int r = N_ * nx_; r < attitudeRow(); ++r) {
      g_l[r] = std::cos(options_.max_tilt);
      g_u[r] = kInfinity;
    }
    // vec(conj(q_end) q_N) = 0, and q_end . q_N >= 0.5: the same rotation, on q_end's side (the winding).
    for (int r = attitudeRow(); r < attitudeRow() + 3; ++r) g_l[r] = g_u[r] = 0.0;
    g_l[attitudeRow() + 3] = 0.5;
    g_u[attitudeRow() + 3] = kInfinity;
    // The rate margin's rows: u - r w^2 >= F_min and u + r w^2 <= F_max (rateRow's order).
    for (int r = rateRow(); r < rateRow() + rateRows(); r += 2) {
      g_l[r] = vehicle_.min_rotor_force;
      g_u[r] = kInfinity;
      g_l[r + 1] = -kInfinity;
      g_u[r + 1] = vehicle_.max_rotor_force;
    }
    (void)m;
    (void)n;
    return true;
  }

  bool get_starting_point(Ipopt::Index, bool init_x, Ipopt::Number* x, bool, Ipopt::Number*, Ipopt::Number*,
                          Ipopt::Index, bool, Ipopt::Number*) override {
    if (!init_x) return false;
    x[0] = guess_.duration;
    for (int k = 0; k <= N_; ++k) pack(guess_.nodes[k], m_.lag(), x + state(k));
    for (int k = 0; k < N_; ++k) {
      for (int j = 0; j < kInputs; ++j) {
        x[input(k) + j] =
            std::clamp(guess_.inputs[k][j], vehicle_.min_rotor_force, vehicle_.max_rotor_force);
      }
    }
    return true;
  }

  bool eval_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number& obj_value) override {
    obj_value = x[0];
    for (int k = 1; k < N_; ++k) {
      for (int j = 0; j < kInputs; ++j) {
        const double d = x[input(k) + j] - x[input(k - 1) + j];
        obj_value += smoothing() * d * d;
      }
    }
    return true;
  }

  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number* grad_f) override {
    std::fill(grad_f, grad_f + n, 0.0);
    grad_f[0] = 1.0;
    for (int k = 1; k < N_; ++k) {
      for (int j = 0; j < kInputs; ++j) {
        const double d = 2.0 * smoothing() * (x[input(k) + j] - x[input(k - 1) + j]);
        grad_f[input(k) + j] += d;
        grad_f[input(k - 1) + j] -= d;
      }
    }
    return true;
  }

  bool eval_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index, Ipopt::Number* g) override {
    for (int k = 0; k < N_; ++k) {
      const Eigen::Map<const Eigen::VectorXd> xk(x + state(k), nx_);
      const Eigen::VectorXd next =
          shootInterval(m_, xk, Eigen::Map<const Eigen::Vector4d>(x + input(k)), x[0], N_, options_.substeps, nullptr);
      for (int i = 0; i < nx_; ++i) g[k * nx_ + i] = next[i] - x[state(k + 1) + i];
    }
    if (tilted_) {
      for (int k = 1; k < N_; ++k) {
        const double* q = x + state(k) + 6;
        const double a = q[0] * q[0] + q[3] * q[3], b = q[1] * q[1] + q[2] * q[2];
        g[N_ * nx_ + k - 1] = (a - b) / (a + b);
      }
    }
    const Eigen::Matrix4d A = attitudeRows();
    const Eigen::Map<const Eigen::Vector4d> qN(x + state(N_) + 6);
    const Eigen::Vector4d relative = A * qN;
    for (int r = 0; r < 4; ++r) g[attitudeRow() + r] = relative[r];
    forEachRateRow([&](int row, int k, int u, double sign) {
      g[row] = x[u] + sign * options_.rate_margin * squaredRollPitchRate(x, k);
    });
    return true;
  }

  bool eval_jac_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index, Ipopt::Index, Ipopt::Index* iRow,
                  Ipopt::Index* jCol, Ipopt::Number* values) override {
    int e = 0;
    if (values == nullptr) {
      for (int k = 0; k < N_; ++k) {
        for (int i = 0; i < nx_; ++i) {
          const int row = k * nx_ + i;
          iRow[e] = row, jCol[e++] = 0;
          for (int j = 0; j < nx_; ++j) iRow[e] = row, jCol[e++] = state(k) + j;
          for (int j = 0; j < kInputs; ++j) iRow[e] = row, jCol[e++] = input(k) + j;
          iRow[e] = row, jCol[e++] = state(k + 1) + i;
        }
      }
      if (tilted_) {
        for (int k = 1; k < N_; ++k) {
          for (int j = 0; j < 4; ++j) iRow[e] = N_ * nx_ + k - 1, jCol[e++] = state(k) + 6 + j;
        }
      }
      for (int r = 0; r < 4; ++r) {
        for (int j = 0; j < 4; ++j) iRow[e] = attitudeRow() + r, jCol[e++] = state(N_) + 6 + j;
      }
      forEachRateRow([&](int row, int k, int u, double) {
        iRow[e] = row, jCol[e++] = u;
        iRow[e] = row, jCol[e++] = state(k) + 10;
        iRow[e] = row, jCol[e++] = state(k) + 11;
      });
      return true;
    }
    Eigen::MatrixXd jacobian;
    for (int k = 0; k < N_; ++k) {
      const Eigen::Map<const Eigen::VectorXd> xk(x + state(k), nx_);
      const Eigen::Map<const Eigen::Vector4d> uk(x + input(k));
      shootInterval(m_, xk, uk, x[0], N_, options_.substeps, &jacobian);
      for (int i = 0; i < nx_; ++i) {
        values[e++] = jacobian(i, nx_ + kInputs);
        for (int j = 0; j < nx_; ++j) values[e++] = jacobian(i, j);
        for (int j = 0; j < kInputs; ++j) values[e++] = jacobian(i, nx_ + j);
        values[e++] = -1.0;
      }
    }
    if (tilted_) {
      for (int k = 1; k < N_; ++k) {
        const double* q = x + state(k) + 6;
        const double a = q[0] * q[0] + q[3] * q[3], b = q[1] * q[1] + q[2] * q[2], n2 = (a + b) * (a + b);
        values[e++] = 4.0 * q[0] * b / n2;
        values[e++] = -4.0 * q[1] * a / n2;
        values[e++] = -4.0 * q[2] * a / n2;
        values[e++] = 4.0 * q[3] * b / n2;
      }
    }
    const Eigen::Matrix4d A = attitudeRows();
    for (int r = 0; r < 4; ++r) {
      for (int j = 0; j < 4; ++j) values[e++] = A(r, j);
    }
    forEachRateRow([&](int, int k, int, double sign) {
      values[e++] = 1.0;
      values[e++] = sign * 2.0 * options_.rate_margin * x[state(k) + 10];
      values[e++] = sign * 2.0 * options_.rate_margin * x[state(k) + 11];
    });
    return true;
  }

  // Hessian of the Lagrangian: the objective is linear; each defect's second derivatives come from
  // central differences of its exact (automatic-differentiation) Jacobian, symmetrised.
  bool eval_h(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number obj_factor, Ipopt::Index,
              const Ipopt::Number* lambda,
              bool, Ipopt::Index, Ipopt::Index* iRow, Ipopt::Index* jCol, Ipopt::Number* values) override {
    const int nz = 1 + nx_ + kInputs;
    const auto column = [&](int k, int j) { return j == 0 ? 0 : j <= nx_ ? state(k) + j - 1 : input(k) + j - 1 - nx_; };
    int e = 0;
    if (values == nullptr) {
      for (int k = 0; k < N_; ++k) {
        for (int a = 0; a < nz; ++a) {
          for (int b = 0; b <= a; ++b) {
            const int ra = column(k, a), cb = column(k, b);
            iRow[e] = std::max(ra, cb), jCol[e++] = std::min(ra, cb);
          }
        }
      }
      if (tilted_) {
        for (int k = 1; k < N_; ++k) {
          for (int a = 0; a < 4; ++a) {
            for (int b = 0; b <= a; ++b) iRow[e] = state(k) + 6 + a, jCol[e++] = state(k) + 6 + b;
          }
        }
      }
      for (int k = 1; k < N_; ++k) {  // the smoothing term (repeated diagonal entries are summed)
        for (int j = 0; j < kInputs; ++j) {
          iRow[e] = input(k) + j, jCol[e++] = input(k) + j;
          iRow[e] = input(k - 1) + j, jCol[e++] = input(k - 1) + j;
          iRow[e] = input(k) + j, jCol[e++] = input(k - 1) + j;
        }
      }
      if (rated_) {
        for (int k = 1; k < N_; ++k) {
          iRow[e] = jCol[e] = state(k) + 10, ++e;
          iRow[e] = jCol[e] = state(k) + 11, ++e;
        }
      }
      return true;
    }
    Eigen::MatrixXd jacobian;
    Eigen::MatrixXd H(nz, nz);
    for (int k = 0; k < N_; ++k) {
      const Eigen::Map<const Eigen::VectorXd> l(lambda + k * nx_, nx_);
      Eigen::VectorXd z(nz);
      z[0] = x[0];
      for (int j = 0; j < nx_; ++j) z[1 + j] = x[state(k) + j];
      for (int j = 0; j < kInputs; ++j) z[1 + nx_ + j] = x[input(k) + j];
      // w(z) = J(z)^T lambda, J's columns ordered (x, u, T) as shootInterval returns them.
      const auto w = [&](const Eigen::VectorXd& zz) {
        shootInterval(m_, zz.segment(1, nx_), zz.tail<kInputs>(), zz[0], N_, options_.substeps, &jacobian);
        const Eigen::VectorXd g = jacobian.transpose() * l;
        Eigen::VectorXd out(nz);
        out[0] = g[nx_ + kInputs];
        out.segment(1, nx_ + kInputs) = g.head(nx_ + kInputs);
        return out;
      };
      for (int j = 0; j < nz; ++j) {
        const double h = 1e-6 * std::max(1.0, std::abs(z[j]));
        Eigen::VectorXd zp = z, zm = z;
        zp[j] += h;
        zm[j] -= h;
        H.col(j) = (w(zp) - w(zm)) / (2.0 * h);
      }
      for (int a = 0; a < nz; ++a) {
        for (int b = 0; b <= a; ++b) values[e++] = 0.5 * (H(a, b) + H(b, a));
      }
    }
    if (tilted_) {
      for (int k = 1; k < N_; ++k) {
        // c = (a - b) / (a + b), a = w^2 + z^2, b = x^2 + y^2: dc/dq = (4 w b, -4 x a, -4 y a, 4 z b) / n^2.
        const double lk = lambda[N_ * nx_ + k - 1];
        const double* q = x + state(k) + 6;
        const auto grad = [](const Eigen::Vector4d& v) {
          const double a = v[0] * v[0] + v[3] * v[3], b = v[1] * v[1] + v[2] * v[2], n2 = (a + b) * (a + b);
          return Eigen::Vector4d(4 * v[0] * b, -4 * v[1] * a, -4 * v[2] * a, 4 * v[3] * b) / n2;
        };
        const Eigen::Vector4d q0(q[0], q[1], q[2], q[3]);
        Eigen::Matrix4d Hq;
        for (int j = 0; j < 4; ++j) {
          Eigen::Vector4d qp = q0, qm = q0;
          qp[j] += 1e-7;
          qm[j] -= 1e-7;
          Hq.col(j) = (grad(qp) - grad(qm)) / 2e-7;
        }
        for (int a = 0; a < 4; ++a) {
          for (int b = 0; b <= a; ++b) values[e++] = lk * 0.5 * (Hq(a, b) + Hq(b, a));
        }
      }
    }
    for (int k = 1; k < N_; ++k) {
      for (int j = 0; j < kInputs; ++j) {
        values[e++] = 2.0 * obj_factor * smoothing();
        values[e++] = 2.0 * obj_factor * smoothing();
        values[e++] = -2.0 * obj_factor * smoothing();
      }
    }
    if (rated_) {
      // Each rate row's Hessian is sign x 2 r on w_x^2 and w_y^2 of its node.
      std::vector<double> curvature(N_ + 1, 0.0);
      forEachRateRow([&](int row, int k, int, double sign) { curvature[k] += lambda[row] * sign * 2.0 * options_.rate_margin; });
      for (int k = 1; k < N_; ++k) {
        values[e++] = curvature[k];
        values[e++] = curvature[k];
      }
    }
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn, Ipopt::Index, const Ipopt::Number* x, const Ipopt::Number*,
                         const Ipopt::Number*, Ipopt::Index, const Ipopt::Number*, const Ipopt::Number*, Ipopt::Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    solution_.duration = x[0];
    solution_.nodes.clear();
    solution_.inputs.clear();
    for (int k = 0; k <= N_; ++k) solution_.nodes.push_back(unpack(x + state(k), m_.lag()));
    for (int k = 0; k < N_; ++k) {
      solution_.inputs.emplace_back(x[input(k)], x[input(k) + 1], x[input(k) + 2], x[input(k) + 3]);
    }
  }

 private:
  int state(int k) const { return 1 + k * nx_; }
  double smoothing() const { return options_.smoothing / N_; }
  int attitudeRow() const { return N_ * nx_ + (tilted_ ? N_ - 1 : 0); }
  // The rate margin's rows, after the attitude's: per interior node k (1..N-1), per input next to it
  // (u_(k-1), then u_k), per rotor, the lower then the upper limit.
  int rateRow() const { return attitudeRow() + 4; }
  int rateRows() const { return rated_ ? 16 * (N_ - 1) : 0; }
  // f(row, node k, index of the input component in x, sign: -1 lower, +1 upper) for each rate row in order.
  template <class F>
  void forEachRateRow(F&& f) const {
    if (!rated_) return;
    int row = rateRow();
    for (int k = 1; k < N_; ++k) {
      for (int a = k - 1; a <= k; ++a) {
        for (int j = 0; j < kInputs; ++j) {
          f(row++, k, input(a) + j, -1.0);
          f(row++, k, input(a) + j, 1.0);
        }
      }
    }
  }
  double squaredRollPitchRate(const double* x, int k) const {
    const double* w = x + state(k) + 10;
    return w[0] * w[0] + w[1] * w[1];
  }
  // Rows mapping q = (w, x, y, z) to (vec(conj(e) q), e . q) for the end attitude e: linear in q.
  Eigen::Matrix4d attitudeRows() const {
    const Eigen::Quaterniond& e = end_.attitude;
    Eigen::Matrix4d A;
    A << -e.x(), e.w(), e.z(), -e.y(),  //
        -e.y(), -e.z(), e.w(), e.x(),   //
        -e.z(), e.y(), -e.x(), e.w(),   //
        e.w(), e.x(), e.y(), e.z();
    return A;
  }
  int input(int k) const { return 1 + (N_ + 1) * nx_ + k * kInputs; }

  const Model m_;
  const VehicleParams vehicle_;
  const BodyState start_, end_;
  const OcpGuess& guess_;
  const OcpOptions options_;
  OcpSolution& solution_;
  const int N_, nx_;
  const bool tilted_, rated_;
};

const char* statusName(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded: return "solved";
    case Ipopt::Solved_To_Acceptable_Level: return "solved to acceptable level";
    case Ipopt::Infeasible_Problem_Detected: return "infeasible problem detected";
    case Ipopt::Search_Direction_Becomes_Too_Small: return "search direction too small";
    case Ipopt::Diverging_Iterates: return "diverging iterates";
    case Ipopt::User_Requested_Stop: return "user requested stop";
    case Ipopt::Feasible_Point_Found: return "feasible point found";
    case Ipopt::Maximum_Iterations_Exceeded: return "maximum iterations exceeded";
    case Ipopt::Restoration_Failed: return "restoration failed";
    case Ipopt::Error_In_Step_Computation: return "error in step computation";
    case Ipopt::Maximum_CpuTime_Exceeded: return "maximum CPU time exceeded";
    default: return "IPOPT error";
  }
}

}  // namespace

Eigen::VectorXd shootInterval(const VehicleParams& vehicle, double motor_time_constant, const Eigen::VectorXd& x,
                              const Eigen::Vector4d& u, double duration, int intervals, int substeps,
                              Eigen::MatrixXd* jacobian) {
  return shootInterval(modelOf(vehicle, motor_time_constant), x, u, duration, intervals, substeps, jacobian);
}

double tiltOf(const Eigen::Quaterniond& q) {
  const Eigen::Vector3d z_B = q.normalized() * Eigen::Vector3d::UnitZ();
  return std::acos(std::clamp(z_B.z(), -1.0, 1.0));
}

BodyState integrate(const VehicleParams& vehicle, const BodyState& start, const std::vector<Eigen::Vector4d>& inputs,
                    double duration, double dt, double motor_time_constant, double* max_tilt) {
  const Model m = modelOf(vehicle, motor_time_constant);
  double x[17];
  pack(start, m.lag(), x);
  const double interval = duration / inputs.size();
  const int steps = std::max(1, static_cast<int>(std::ceil(interval / dt)));
  double tilt = tiltOf(start.attitude);
  for (const Eigen::Vector4d& u : inputs) {
    for (int s = 0; s < steps; ++s) {
      rk4(m, x, u.data(), interval / steps, 1);
      tilt = std::max(tilt, tiltOf(Eigen::Quaterniond(x[6], x[7], x[8], x[9])));
    }
  }
  if (max_tilt != nullptr) *max_tilt = tilt;
  BodyState end = unpack(x, m.lag());
  end.attitude.normalize();
  return end;
}

BodyState stateOf(const VehicleParams& vehicle, const TransferTrajectory& transfer, double t) {
  VehicleState s;
  flatToState(vehicle, transfer.evaluate(t), &s);
  BodyState b;
  b.position = s.position;
  b.velocity = s.velocity;
  b.attitude = Eigen::Quaterniond(s.R_W_B);
  b.omega_B = s.omega_B;
  b.rotor_forces = s.rotor_forces;
  return b;
}

OcpGuess guessFrom(const VehicleParams& vehicle, const TransferTrajectory& transfer, int intervals) {
  OcpGuess guess;
  guess.duration = transfer.duration();
  const double h = transfer.duration() / intervals;
  for (int k = 0; k <= intervals; ++k) {
    BodyState b = stateOf(vehicle, transfer, k * h);
    if (k > 0 && b.attitude.coeffs().dot(guess.nodes.back().attitude.coeffs()) < 0.0) {
      b.attitude.coeffs() = -b.attitude.coeffs();
    }
    guess.nodes.push_back(b);
    if (k < intervals) guess.inputs.push_back(stateOf(vehicle, transfer, (k + 0.5) * h).rotor_forces);
  }
  return guess;
}

OcpSolution solveMinTime(const VehicleParams& vehicle, const BodyState& start, const BodyState& end,
                         const OcpGuess& guess, const OcpOptions& options) {
  OcpSolution solution;
  if (vehicle.com_offset.norm() > 0.0) {
    solution.status = "the reference model has its centre of mass at the body origin (no payload)";
    return solution;
  }
  if (options.intervals < 2 || static_cast<int>(guess.nodes.size()) != options.intervals + 1 ||
      static_cast<int>(guess.inputs.size()) != options.intervals || !(guess.duration > 0.0)) {
    solution.status = "the guess needs intervals + 1 nodes, intervals inputs and a duration > 0";
    return solution;
  }
  const Model model = modelOf(vehicle, options.motor_time_constant);
  Ipopt::SmartPtr<Ipopt::TNLP> nlp = new MinTimeNlp(model, vehicle, start, end, guess, options, &solution);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetStringValue("sb", "yes");
  app->Options()->SetIntegerValue("print_level", options.print_level);
  app->Options()->SetIntegerValue("max_iter", options.max_iterations);
  app->Options()->SetNumericValue("tol", options.tolerance);
  app->Options()->SetNumericValue("acceptable_tol", 1e-6);
  app->Options()->SetNumericValue("constr_viol_tol", 1e-9);
  app->Options()->SetStringValue("mu_strategy", options.mu_strategy);
  if (!options.exact_hessian) app->Options()->SetStringValue("hessian_approximation", "limited-memory");
  const auto t0 = std::chrono::steady_clock::now();
  Ipopt::ApplicationReturnStatus status = app->Initialize();
  if (status == Ipopt::Solve_Succeeded) status = app->OptimizeTNLP(nlp);
  solution.solve_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  solution.status = statusName(status);
  solution.converged = status == Ipopt::Solve_Succeeded || status == Ipopt::Solved_To_Acceptable_Level;
  if (Ipopt::IsValid(app->Statistics())) solution.iterations = app->Statistics()->IterationCount();
  if (solution.inputs.empty()) return solution;

  const BodyState reached = integrate(vehicle, start, solution.inputs, solution.duration, options.verify_dt,
                                      options.motor_time_constant, &solution.max_tilt);
  solution.end_position_error = (reached.position - end.position).norm();
  solution.end_velocity_error = (reached.velocity - end.velocity).norm();
  solution.end_attitude_error = reached.attitude.angularDistance(end.attitude);
  solution.end_rate_error = (reached.omega_B - end.omega_B).norm();
  solution.min_force = solution.max_force = solution.inputs[0][0];
  for (const Eigen::Vector4d& u : solution.inputs) {
    solution.min_force = std::min(solution.min_force, u.minCoeff());
    solution.max_force = std::max(solution.max_force, u.maxCoeff());
  }
  return solution;
}

}  // namespace optimality
}  // namespace quad_grasp_planner
