// Newton-Euler dynamics of the quadrotor (with an optional payload at the gripper centre), thesis
// ch. 2 eq. 2.3, 2.7, 2.8 generalised to a centre of mass c away from the body origin O_B:
//   M a_com = R (u1 e3) - M g e3 - c_d v_com,                a_com = a + R (w_dot x c + w x (w x c))
//   J_c w_dot + w x J_c w = tau_O - c x (u1 e3),             q_dot = 1/2 q (0, w)
//   F_i_dot = (sat(F_i_cmd) - F_i) / tau_motor
// tau_O sums r_i x (F_i e3) over the hubs and the reaction torques +-k_M/k_F F_i (rotors 1 and 3
// give +, 2 and 4 give -), from the geometry rather than from an allocation matrix.
#include "quad_sim_ode/quadrotor_sim.h"

#include <Eigen/LU>
#include <boost/numeric/odeint.hpp>
#include <cmath>
#include <sstream>

namespace quad_sim_ode {
namespace {

Eigen::Matrix3d pointInertia(double mass, const Eigen::Vector3d& r) {
  return mass * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose());
}

}  // namespace

std::string SimParams::validate() const {
  std::ostringstream s;
  if (!(mass > 0.0)) s << "mass = " << mass << " kg must be > 0";
  else if (!inertia.allFinite() || !inertia.isApprox(inertia.transpose(), 1e-9) ||
           inertia.determinant() <= 0.0) s << "inertia must be finite, symmetric and positive definite";
  else if (!(arm_length > 0.0)) s << "arm_length = " << arm_length << " m must be > 0";
  else if (!(drag_to_thrust > 0.0)) s << "drag_to_thrust must be > 0";
  else if (!(min_rotor_force >= 0.0) || !(max_rotor_force > min_rotor_force))
    s << "rotor force limits [" << min_rotor_force << ", " << max_rotor_force << "] N are inconsistent";
  else if (!(motor_time_constant >= 0.0)) s << "motor_time_constant must be >= 0 s";
  else if (!(linear_drag >= 0.0)) s << "linear_drag must be >= 0";
  else if (!(gravity > 0.0)) s << "gravity must be > 0";
  else if (!gripper_offset.allFinite()) s << "gripper_offset must be finite";
  return s.str();
}

QuadrotorSim::QuadrotorSim(const SimParams& params) : params_(params) { updateMassProperties(); }

void QuadrotorSim::updateMassProperties() {
  const double total = params_.mass + payload_mass_;
  com_B_ = payload_mass_ * params_.gripper_offset / total;
  inertia_com_ = params_.inertia + pointInertia(params_.mass, -com_B_) +
                 pointInertia(payload_mass_, params_.gripper_offset - com_B_);
  inertia_com_inverse_ = inertia_com_.inverse();
}

void QuadrotorSim::reset(const SimState& state) {
  state_ = state;
  state_.attitude.normalize();
  command_ = state.rotor_forces;
}

void QuadrotorSim::resetHover(const Eigen::Vector3d& position, double yaw) {
  SimState s;
  s.position = position;
  s.attitude = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  s.rotor_forces.setConstant(totalMass() * params_.gravity / 4.0);
  s.on_ground = position.z() + std::min(0.0, params_.gripper_offset.z()) <= params_.ground_height;
  reset(s);
}

void QuadrotorSim::setRotorCommand(const Eigen::Vector4d& forces) {
  for (int i = 0; i < 4; ++i) {
    const double f = std::isfinite(forces(i)) ? forces(i) : params_.min_rotor_force;
    command_(i) = std::clamp(f, params_.min_rotor_force, params_.max_rotor_force);
  }
}

void QuadrotorSim::attachPayload(double mass) {
  // Keep the motion of the body origin continuous; the new mass properties apply from now on.
  payload_mass_ = std::max(0.0, mass);
  updateMassProperties();
}

void QuadrotorSim::detachPayload() {
  payload_mass_ = 0.0;
  updateMassProperties();
}

void QuadrotorSim::wrenchOf(const double* forces, double* thrust, Eigen::Vector3d* torque_B) const {
  const double l = params_.arm_length, c = params_.drag_to_thrust;
  const Eigen::Vector3d hubs[4] = {{l, 0, 0}, {0, l, 0}, {-l, 0, 0}, {0, -l, 0}};
  const double spin[4] = {1.0, -1.0, 1.0, -1.0};
  *thrust = 0.0;
  torque_B->setZero();
  for (int i = 0; i < 4; ++i) {
    *thrust += forces[i];
    *torque_B += hubs[i].cross(forces[i] * Eigen::Vector3d::UnitZ()) + spin[i] * c * forces[i] * Eigen::Vector3d::UnitZ();
  }
}

void QuadrotorSim::wrench(double* thrust, Eigen::Vector3d* torque_B) const {
  wrenchOf(state_.rotor_forces.data(), thrust, torque_B);
}

Eigen::Vector3d QuadrotorSim::gripperPosition() const {
  return state_.position + state_.attitude * params_.gripper_offset;
}

Eigen::Vector3d QuadrotorSim::gripperVelocity() const {
  return state_.velocity + state_.attitude * state_.omega_B.cross(params_.gripper_offset);
}

QuadrotorSim::OdeState QuadrotorSim::pack() const {
  OdeState x;
  for (int i = 0; i < 3; ++i) {
    x[i] = state_.position(i);
    x[3 + i] = state_.velocity(i);
    x[10 + i] = state_.omega_B(i);
  }
  x[6] = state_.attitude.w();
  x[7] = state_.attitude.x();
  x[8] = state_.attitude.y();
  x[9] = state_.attitude.z();
  for (int i = 0; i < 4; ++i) x[13 + i] = state_.rotor_forces(i);
  return x;
}

void QuadrotorSim::unpack(const OdeState& x) {
  state_.position = Eigen::Vector3d(x[0], x[1], x[2]);
  state_.velocity = Eigen::Vector3d(x[3], x[4], x[5]);
  state_.attitude = Eigen::Quaterniond(x[6], x[7], x[8], x[9]).normalized();
  state_.omega_B = Eigen::Vector3d(x[10], x[11], x[12]);
  for (int i = 0; i < 4; ++i) {
    state_.rotor_forces(i) = std::clamp(x[13 + i], params_.min_rotor_force, params_.max_rotor_force);
  }
}

void QuadrotorSim::derivative(const OdeState& x, OdeState& dxdt, double /*t*/) const {
  const Eigen::Vector3d v(x[3], x[4], x[5]);
  const Eigen::Quaterniond q(x[6], x[7], x[8], x[9]);
  const Eigen::Matrix3d R = q.normalized().toRotationMatrix();
  const Eigen::Vector3d w(x[10], x[11], x[12]);
  double thrust = 0.0;
  Eigen::Vector3d torque_origin;
  wrenchOf(&x[13], &thrust, &torque_origin);
  const double total = totalMass();
  const Eigen::Vector3d thrust_B = thrust * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d w_dot =
      inertia_com_inverse_ * (torque_origin - com_B_.cross(thrust_B) - w.cross(inertia_com_ * w));
  const Eigen::Vector3d v_com = v + R * w.cross(com_B_);
  const Eigen::Vector3d a_com =
      (R * thrust_B - params_.linear_drag * v_com) / total - params_.gravity * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d a = a_com - R * (w_dot.cross(com_B_) + w.cross(w.cross(com_B_)));
  const Eigen::Quaterniond q_dot(0.5 * (q * Eigen::Quaterniond(0.0, w.x(), w.y(), w.z())).coeffs());
  for (int i = 0; i < 3; ++i) {
    dxdt[i] = v(i);
    dxdt[3 + i] = a(i);
    dxdt[10 + i] = w_dot(i);
  }
  dxdt[6] = q_dot.w();
  dxdt[7] = q_dot.x();
  dxdt[8] = q_dot.y();
  dxdt[9] = q_dot.z();
  for (int i = 0; i < 4; ++i) {
    dxdt[13 + i] = params_.motor_time_constant > 0.0
                       ? (command_(i) - x[13 + i]) / params_.motor_time_constant
                       : 0.0;
  }
}

void QuadrotorSim::step(double dt) {
  if (params_.motor_time_constant <= 0.0) state_.rotor_forces = command_;
  OdeState x = pack();
  boost::numeric::odeint::runge_kutta4<OdeState> stepper;
  stepper.do_step([this](const OdeState& s, OdeState& d, double t) { derivative(s, d, t); }, x, time_, dt);
  unpack(x);
  time_ += dt;
  // Ground plane: neither the body origin nor the gripper centre (the lowest point of the vehicle, 0.7 m
  // below the origin when level) goes below it. Contact is inelastic, with friction: the vehicle comes to
  // rest level at its yaw, standing on the lower of the two, until the thrust lifts it. A touchdown is
  // reported with the vertical speed of the point that touched.
  const Eigen::Vector3d r_g = state_.attitude * params_.gripper_offset;
  const bool gripper_lower = r_g.z() < 0.0;
  const double lowest = gripper_lower ? r_g.z() : 0.0;  // below the origin [m]
  if (state_.position.z() + lowest <= params_.ground_height) {
    if (!state_.on_ground) {
      const Eigen::Vector3d v_point =
          state_.velocity + (gripper_lower ? state_.attitude * state_.omega_B.cross(params_.gripper_offset)
                                           : Eigen::Vector3d::Zero());
      last_touchdown_speed_ = std::max(0.0, -v_point.z());
      ++touchdowns_;
    }
    double thrust = 0.0;
    Eigen::Vector3d torque;
    wrench(&thrust, &torque);
    const double lift = thrust * (state_.attitude * Eigen::Vector3d::UnitZ()).z();
    state_.position.z() = params_.ground_height - lowest;
    if (state_.velocity.z() <= 0.0 || lift <= totalMass() * params_.gravity) {
      state_.velocity.setZero();
      state_.omega_B.setZero();
      const Eigen::Matrix3d R = state_.attitude.toRotationMatrix();
      const double yaw = std::atan2(R(1, 0), R(0, 0));
      state_.attitude = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
      state_.position.z() = params_.ground_height - std::min(0.0, params_.gripper_offset.z());
      state_.on_ground = true;
    }
  } else {
    state_.on_ground = false;
  }
}

Eigen::Vector3d QuadrotorSim::acceleration() const {
  if (state_.on_ground) return Eigen::Vector3d::Zero();
  OdeState d;
  derivative(pack(), d, time_);
  return Eigen::Vector3d(d[3], d[4], d[5]);
}

}  // namespace quad_sim_ode
