// Gripper-closure trajectories: horizontal circle (thesis 6.1), vertical circle (6.2, ODE 6.12),
// translated with the target velocity (6.3, eq. 6.19). See closure.h for the construction.
#include "quad_grasp_planner/closure.h"

#include <algorithm>
#include <boost/numeric/odeint.hpp>
#include <cmath>
#include <limits>
#include <sstream>

#include "quad_grasp_planner/geometry.h"

namespace quad_grasp_planner {
namespace {

using XiState = std::array<double, 2>;  // (xi, xi_dot)

// Right-hand side of the vertical-circle ODE (6.12) as a first-order system.
struct VerticalCircleOde {
  double a;  // g / (rho cos beta)
  double b;  // -tan beta
  double beta;
  double xiDdot(double xi, double xi_dot) const { return a * std::sin(xi + beta) + b * xi_dot * xi_dot; }
  void operator()(const XiState& x, XiState& dxdt, double /*t*/) const {
    dxdt[0] = x[1];
    dxdt[1] = xiDdot(x[0], x[1]);
  }
  // (xi, xi', xi'', xi''', xi'''') from (xi, xi') by differentiating the ODE.
  std::array<double, 5> derivatives(double xi, double xi_dot) const {
    const double s = std::sin(xi + beta), c = std::cos(xi + beta);
    const double x2 = a * s + b * xi_dot * xi_dot;
    const double x3 = a * c * xi_dot + 2.0 * b * xi_dot * x2;
    const double x4 = -a * s * xi_dot * xi_dot + a * c * x2 + 2.0 * b * (x2 * x2 + xi_dot * x3);
    return {xi, xi_dot, x2, x3, x4};
  }
};

VerticalCircleOde verticalOde(const VehicleParams& v) {
  const double beta = v.gripper_zenith, rho = v.gripper_radius;
  return {v.gravity / (rho * std::cos(beta)), -std::tan(beta), beta};
}

// d^m/dtheta^m of the elementary rotation about `axis` (0 = x, 1 = y, 2 = z) at angle theta.
Eigen::Matrix3d rotationAngleDerivative(int axis, double theta, int m) {
  Eigen::Matrix3d d = Eigen::Matrix3d::Zero();
  const double c = std::cos(theta + m * M_PI_2), s = std::sin(theta + m * M_PI_2);
  const int i = (axis + 1) % 3, j = (axis + 2) % 3;  // the rotated plane (i, j), right-handed
  d(i, i) = c;
  d(j, j) = c;
  d(i, j) = -s;
  d(j, i) = s;
  if (m == 0) d(axis, axis) = 1.0;
  return d;
}

// Time derivatives 0..4 of R_axis(theta(t)) from theta's derivatives (Faa di Bruno).
std::array<Eigen::Matrix3d, 5> rotationTimeDerivatives(int axis, const std::array<double, 5>& th) {
  std::array<Eigen::Matrix3d, 5> d;
  for (int m = 0; m < 5; ++m) d[m] = rotationAngleDerivative(axis, th[0], m);
  const double t1 = th[1], t2 = th[2], t3 = th[3], t4 = th[4];
  return {d[0],
          d[1] * t1,
          d[2] * t1 * t1 + d[1] * t2,
          d[3] * t1 * t1 * t1 + d[2] * (3.0 * t1 * t2) + d[1] * t3,
          d[4] * std::pow(t1, 4) + d[3] * (6.0 * t1 * t1 * t2) + d[2] * (3.0 * t2 * t2 + 4.0 * t1 * t3) +
              d[1] * t4};
}

// Classical RK4 step of size h for the vertical ODE.
XiState rk4Step(const VerticalCircleOde& ode, const XiState& x, double h) {
  boost::numeric::odeint::runge_kutta4<XiState> stepper;
  XiState out = x;
  stepper.do_step(ode, out, 0.0, h);
  return out;
}

}  // namespace

const char* toString(ClosureClass c) {
  return c == ClosureClass::kHorizontal ? "horizontal" : "vertical";
}

bool parseClosureClass(const std::string& name, ClosureClass* out) {
  if (name == "horizontal") {
    *out = ClosureClass::kHorizontal;
  } else if (name == "vertical") {
    *out = ClosureClass::kVertical;
  } else {
    return false;
  }
  return true;
}

void horizontalXiInterval(double beta, double* lower, double* upper) {
  *lower = std::max(0.0, M_PI_2 - beta);
  *upper = M_PI - beta;
}

std::string ClosureTrajectory::create(const VehicleParams& vehicle, const ClosureParams& p,
                                      const Eigen::Vector3d& target_position,
                                      const Eigen::Vector3d& target_velocity) {
  std::ostringstream why;
  if (!std::isfinite(p.zeta) || !std::isfinite(p.xi) || !std::isfinite(p.xi_rate) ||
      !std::isfinite(p.duration) || !target_position.allFinite() || !target_velocity.allFinite()) {
    return "closure parameters or target state are not finite";
  }
  if (!(p.duration > 0.0)) {
    why << "closure duration T_g = " << p.duration << " s must be > 0";
    return why.str();
  }
  const double alpha = vehicle.gripper_azimuth, beta = vehicle.gripper_zenith;
  vehicle_ = vehicle;
  params_ = p;
  target_position_ = target_position;
  target_velocity_ = target_velocity;
  omega_zeta_ = 0.0;
  xi_grid_.clear();

  if (p.closure_class == ClosureClass::kHorizontal) {
    if (p.direction != 1 && p.direction != -1) {
      why << "horizontal closure direction = " << p.direction << " must be +1 or -1";
      return why.str();
    }
    double lower = 0.0, upper = 0.0;
    horizontalXiInterval(beta, &lower, &upper);
    const bool hovering = std::abs(p.xi - upper) < 1e-12;
    if (!hovering && !(p.xi > lower && p.xi <= upper)) {
      why << "horizontal closure: xi_g = " << p.xi << " rad is outside the admissible interval ("
          << lower << ", " << upper << "] for gripper zenith beta = " << beta << " rad (eq. 6.10)";
      return why.str();
    }
    if (!hovering) {
      const double omega_sq =
          -vehicle.gravity * std::tan(p.xi + beta) / (vehicle.gripper_radius * std::sin(p.xi));
      omega_zeta_ = p.direction * std::sqrt(std::max(0.0, omega_sq));
    }
    R_R_B_ = rotY(p.xi + beta - M_PI) * rotZ(M_PI - alpha);
  } else {
    if (std::abs(std::cos(beta)) < 1e-9) {
      why << "vertical closure undefined for gripper zenith beta = " << beta
          << " rad: cos(beta) = 0 makes ODE 6.12 singular";
      return why.str();
    }
    R_R_B_ = rotY(beta - M_PI) * rotZ(M_PI - alpha);
    // Integrate (6.12) once on a uniform grid (evaluate() refines with one RK4 step) and check that
    // the thrust (6.11) stays positive along it.
    const VerticalCircleOde ode = verticalOde(vehicle);
    const int steps = std::max(4, static_cast<int>(std::ceil(p.duration / 1e-3)));
    grid_step_ = p.duration / steps;
    xi_grid_.resize(steps + 1);
    XiState x{p.xi, p.xi_rate};
    namespace odeint = boost::numeric::odeint;
    auto stepper = odeint::make_dense_output(1e-12, 1e-12, odeint::runge_kutta_dopri5<XiState>());
    std::vector<double> times(steps + 1);
    for (int i = 0; i <= steps; ++i) times[i] = i * grid_step_;
    int index = 0;
    odeint::integrate_times(stepper, ode, x, times.begin(), times.end(), grid_step_,
                            [this, &index](const XiState& s, double) { xi_grid_[index++] = s; });
    for (int i = 0; i <= steps; ++i) {
      if (!(thrust(i * grid_step_) > 0.0)) {
        why << "vertical closure (xi_g = " << p.xi << " rad, xi_dot_g = " << p.xi_rate
            << " rad/s): thrust stays positive only for about " << std::max(0, i - 1) * grid_step_
            << " s < T_g = " << p.duration << " s (eq. 6.11)";
        xi_grid_.clear();
        return why.str();
      }
    }
  }
  r_B_R_ = -R_R_B_ * vehicle.gripperOffsetBody();

  // Yaw at tau = 0 on the flat map's branch; the flat map must be regular along the closure.
  double yaw = 0.0;
  if (!flatYawFromRotation(attitude(0.0), &yaw)) {
    return "closure attitude has an undefined yaw (pitch or roll at 90 deg)";
  }
  yaw0_ = yaw;
  // One pass over the closure: flat-map regularity and the range of the rotor forces (constant for
  // the horizontal class).
  min_force_ = std::numeric_limits<double>::infinity();
  max_force_ = -std::numeric_limits<double>::infinity();
  const int checks = p.closure_class == ClosureClass::kHorizontal ? 1 : kVerticalChecks;
  for (int i = 0; i <= checks; ++i) {
    VehicleState state;
    const double tau = p.duration * i / checks;
    const FlatMapStatus status = flatToState(vehicle, evaluate(tau), &state);
    if (status != FlatMapStatus::kOk) {
      why << "closure passes a flat-map singularity at tau = " << tau << " s: " << toString(status);
      return why.str();
    }
    min_force_ = std::min(min_force_, state.rotor_forces.minCoeff());
    max_force_ = std::max(max_force_, state.rotor_forces.maxCoeff());
  }
  return "";
}

void ClosureTrajectory::setYawReference(double reference) { yaw0_ = unwrapNear(yaw0_, reference); }

std::array<double, 5> ClosureTrajectory::xiDerivatives(double tau) const {
  if (params_.closure_class == ClosureClass::kHorizontal || xi_grid_.empty()) {
    return {params_.xi, 0.0, 0.0, 0.0, 0.0};
  }
  tau = std::clamp(tau, 0.0, params_.duration);
  const int i = std::min(static_cast<int>(tau / grid_step_), static_cast<int>(xi_grid_.size()) - 1);
  const VerticalCircleOde ode = verticalOde(vehicle_);
  const double h = tau - i * grid_step_;
  const XiState x = h > 0.0 ? rk4Step(ode, xi_grid_[i], h) : xi_grid_[i];
  return ode.derivatives(x[0], x[1]);
}

std::array<Eigen::Matrix3d, 5> ClosureTrajectory::frameDerivatives(double tau) const {
  if (params_.closure_class == ClosureClass::kHorizontal) {
    return rotationTimeDerivatives(2, {params_.zeta + omega_zeta_ * tau, omega_zeta_, 0, 0, 0});
  }
  std::array<Eigen::Matrix3d, 5> d = rotationTimeDerivatives(1, xiDerivatives(tau));
  const Eigen::Matrix3d rz = rotZ(params_.zeta);
  for (auto& m : d) m = rz * m;
  return d;
}

Eigen::Matrix3d ClosureTrajectory::attitude(double tau) const {
  return frameDerivatives(std::clamp(tau, 0.0, params_.duration))[0] * R_R_B_;
}

FlatOutput ClosureTrajectory::evaluate(double tau) const {
  tau = std::clamp(tau, 0.0, params_.duration);
  const std::array<Eigen::Matrix3d, 5> d = frameDerivatives(tau);
  FlatOutput f;
  f.position = targetPosition(tau) + d[0] * r_B_R_;
  f.velocity = target_velocity_ + d[1] * r_B_R_;
  f.acceleration = d[2] * r_B_R_;
  f.jerk = d[3] * r_B_R_;
  f.snap = d[4] * r_B_R_;
  // Yaw: heading of x_B (flipped when the vehicle is upside down), psi = atan2(s x_y, s x_x).
  const Eigen::Vector3d c = R_R_B_.col(0);
  const Eigen::Vector3d x0 = d[0] * c, x1 = d[1] * c, x2 = d[2] * c;
  const double s = (d[0] * R_R_B_.col(2)).z() >= 0.0 ? 1.0 : -1.0;
  const double den = x0.x() * x0.x() + x0.y() * x0.y();
  const double num = x0.x() * x1.y() - x0.y() * x1.x();
  const double reference = yaw0_ + omega_zeta_ * tau;
  f.yaw = unwrapNear(std::atan2(s * x0.y(), s * x0.x()), reference);
  f.yaw_rate = num / den;
  f.yaw_acceleration = (x0.x() * x2.y() - x0.y() * x2.x()) / den -
                       num * 2.0 * (x0.x() * x1.x() + x0.y() * x1.y()) / (den * den);
  return f;
}

double ClosureTrajectory::thrust(double tau) const {
  const double m = vehicle_.mass, g = vehicle_.gravity, beta = vehicle_.gripper_zenith;
  const double rho = vehicle_.gripper_radius;
  if (params_.closure_class == ClosureClass::kHorizontal) {
    return -m * g / std::cos(params_.xi + beta);  // eq. 6.2
  }
  const std::array<double, 5> x = xiDerivatives(tau);
  return m * rho * (x[1] * x[1] * std::cos(beta) - x[2] * std::sin(beta)) -
         m * g * std::cos(x[0] + beta);
}

void ClosureTrajectory::rotorForceRange(double* min_force, double* max_force) const {
  *min_force = min_force_;
  *max_force = max_force_;
}

double ClosureTrajectory::verticalThrustDuration(const VehicleParams& vehicle, double xi,
                                                 double xi_rate, double max_duration, double dt) {
  if (std::abs(std::cos(vehicle.gripper_zenith)) < 1e-9 || !(dt > 0.0)) return 0.0;
  const VerticalCircleOde ode = verticalOde(vehicle);
  const double m = vehicle.mass, g = vehicle.gravity, beta = vehicle.gripper_zenith;
  const double rho = vehicle.gripper_radius;
  const auto thrust = [&](const XiState& x) {
    const double xi_ddot = ode.xiDdot(x[0], x[1]);
    return m * rho * (x[1] * x[1] * std::cos(beta) - xi_ddot * std::sin(beta)) -
           m * g * std::cos(x[0] + beta);
  };
  XiState x{xi, xi_rate};
  double t = 0.0;
  if (!(thrust(x) > 0.0)) return 0.0;
  while (t < max_duration) {
    const double h = std::min(dt, max_duration - t);
    const XiState next = rk4Step(ode, x, h);
    if (!(thrust(next) > 0.0) || !std::isfinite(next[0]) || !std::isfinite(next[1])) {
      // Bisect the sign change inside the step.
      double lo = 0.0, hi = h;
      for (int i = 0; i < 40; ++i) {
        const double mid = 0.5 * (lo + hi);
        (thrust(rk4Step(ode, x, mid)) > 0.0 ? lo : hi) = mid;
      }
      return t + lo;
    }
    x = next;
    t += h;
  }
  return max_duration;
}

}  // namespace quad_grasp_planner
