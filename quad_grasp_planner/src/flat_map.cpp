// Forward and inverse flat maps. Thesis eq. 4.1-4.13 and section 4.3, re-derived for ZYX angles:
//   m a = u1 z_B - m g e3                          (eq. 2.7)
//   z_B_dot = w x z_B = q x_B - p y_B              (eq. 2.3)  -> p = -h.y_B, q = h.x_B
//   x_B . y_C = 0 differentiated once and twice     -> r, r_dot (thesis' corrected third components)
//   J w_dot + w x J w = tau                         (eq. 2.8)
#include "quad_grasp_planner/flat_map.h"

#include <Eigen/Cholesky>
#include <cmath>

namespace quad_grasp_planner {
namespace {

constexpr double kMinThrustAccel = 1e-6;  // |t| below this [m/s^2]: thrust direction undefined
constexpr double kMinCosRoll = 1e-6;
constexpr double kMinCosPitch = 1e-6;

inline bool allFinite(const FlatOutput& f) {
  return f.position.allFinite() && f.velocity.allFinite() && f.acceleration.allFinite() &&
         f.jerk.allFinite() && f.snap.allFinite() && std::isfinite(f.yaw) &&
         std::isfinite(f.yaw_rate) && std::isfinite(f.yaw_acceleration);
}

// Quantities of the yaw constraint x_B . y_C = 0 (world frame) and their time derivatives, with
// x_C = (cos psi, sin psi, 0), y_C = (-sin psi, cos psi, 0):
//   n = y_B . y_C = |y_C x z_B|, c1 = y_C . z_B, c2 = x_B . x_C.
// Constraint, first derivative:  r n = q c1 + psi_dot c2.
struct YawTerms {
  double n, c1, c2;
  double y_b_dot_x_c, z_b_dot_x_c;
};

inline YawTerms yawTerms(const Eigen::Matrix3d& R, double cos_yaw, double sin_yaw) {
  const Eigen::Vector3d x_c(cos_yaw, sin_yaw, 0.0);
  const Eigen::Vector3d y_c(-sin_yaw, cos_yaw, 0.0);
  return {R.col(1).dot(y_c), y_c.dot(R.col(2)), R.col(0).dot(x_c), R.col(1).dot(x_c),
          R.col(2).dot(x_c)};
}

// Time derivatives of n, c1, c2 given the body rates (p, q, r) and yaw rate:
//   x_B_dot = r y_B - q z_B, y_B_dot = p z_B - r x_B, z_B_dot = q x_B - p y_B,
//   x_C_dot = psi_dot y_C, y_C_dot = -psi_dot x_C.
struct YawTermRates {
  double n_dot, c1_dot, c2_dot;
};

inline YawTermRates yawTermRates(const YawTerms& k, const Eigen::Vector3d& w, double yaw_rate) {
  const double p = w.x(), q = w.y(), r = w.z();
  return {p * k.c1 - yaw_rate * k.y_b_dot_x_c,   // n_dot (x_B . y_C = 0)
          -yaw_rate * k.z_b_dot_x_c - p * k.n,   // c1_dot
          r * k.y_b_dot_x_c - q * k.z_b_dot_x_c};  // c2_dot (x_B . y_C = 0)
}

}  // namespace

const char* toString(FlatMapStatus status) {
  switch (status) {
    case FlatMapStatus::kOk: return "ok";
    case FlatMapStatus::kNonFinite: return "non-finite input (NaN or Inf)";
    case FlatMapStatus::kThrustDirectionUndefined:
      return "thrust direction undefined (acceleration equals -g: free fall)";
    case FlatMapStatus::kRollSingular: return "roll singular (cos(roll) ~ 0: x_B undefined)";
    case FlatMapStatus::kPitchSingular: return "pitch singular (cos(pitch) ~ 0: yaw undefined)";
  }
  return "unknown";
}

bool flatYawFromRotation(const Eigen::Matrix3d& R, double* yaw) {
  // y_C lies in span(y_B, z_B) and is horizontal: y_C ~ R33 y_B - R32 z_B, oriented so y_C.y_B > 0.
  const double r33 = R(2, 2), r32 = R(2, 1);
  const double norm = std::hypot(r33, r32);  // = |cos(pitch)|
  if (!(norm > kMinCosPitch) || !(std::abs(r33) > kMinCosRoll * norm)) return false;
  const double sign = r33 > 0.0 ? 1.0 : -1.0;
  const Eigen::Vector3d y_c = sign * (r33 * R.col(1) - r32 * R.col(2)) / norm;
  *yaw = std::atan2(-y_c.x(), y_c.y());
  return true;
}

FlatMapStatus flatAttitude(const VehicleParams& vehicle, const Eigen::Vector3d& acceleration, double cos_yaw,
                           double sin_yaw, FlatAttitude* out) {
  const Eigen::Vector3d t = acceleration + vehicle.gravity * Eigen::Vector3d::UnitZ();
  const double t_norm = t.norm();
  if (!(t_norm > kMinThrustAccel)) return FlatMapStatus::kThrustDirectionUndefined;

  // Attitude (eq. 4.2-4.4).
  const Eigen::Vector3d z_b = t / t_norm;
  const Eigen::Vector3d y_c(-sin_yaw, cos_yaw, 0.0);
  const Eigen::Vector3d x_tilde = y_c.cross(z_b);
  const double n = x_tilde.norm();
  if (!(n > kMinCosRoll)) return FlatMapStatus::kRollSingular;
  FlatAttitude& a = *out;
  a.cos_yaw = cos_yaw;
  a.sin_yaw = sin_yaw;
  a.thrust_acceleration = t_norm;
  a.R_W_B.col(0) = x_tilde / n;
  a.R_W_B.col(2) = z_b;
  a.R_W_B.col(1) = z_b.cross(a.R_W_B.col(0));
  const YawTerms k = yawTerms(a.R_W_B, cos_yaw, sin_yaw);
  a.n = k.n;
  a.c1 = k.c1;
  a.c2 = k.c2;
  a.y_b_dot_x_c = k.y_b_dot_x_c;
  a.z_b_dot_x_c = k.z_b_dot_x_c;
  return FlatMapStatus::kOk;
}

void flatStateFromAttitude(const VehicleParams& vehicle, const FlatAttitude& a, const FlatOutput& f, VehicleState* out) {
  const double m = vehicle.mass;
  const Eigen::Matrix3d& R = a.R_W_B;
  const Eigen::Vector3d z_b = R.col(2);
  const YawTerms k{a.n, a.c1, a.c2, a.y_b_dot_x_c, a.z_b_dot_x_c};

  // Thrust and its derivatives (eq. 4.2, 4.4, 4.9).
  const double u1 = m * a.thrust_acceleration;
  const double u1_dot = m * z_b.dot(f.jerk);
  // h = w x z_B (eq. 4.5).
  const Eigen::Vector3d h = (m / u1) * (f.jerk - z_b.dot(f.jerk) * z_b);
  Eigen::Vector3d w;  // body rates (p, q, r)
  w.x() = -h.dot(R.col(1));
  w.y() = h.dot(R.col(0));
  w.z() = (w.y() * k.c1 + f.yaw_rate * k.c2) / k.n;  // corrected third component
  const Eigen::Vector3d w_W = R * w;
  const double u1_ddot = m * (h.dot(f.jerk) + z_b.dot(f.snap));

  // Angular acceleration: z_B_ddot = w_dot x z_B + w x (w x z_B), m s = u1'' z_B + 2 u1' z_B' + u1 z_B''.
  const Eigen::Vector3d z_b_ddot = (m * f.snap - u1_ddot * z_b - 2.0 * u1_dot * h) / u1;
  const Eigen::Vector3d l = z_b_ddot - w_W.cross(h);  // w_dot x z_B (eq. 4.11)
  Eigen::Vector3d w_dot;
  w_dot.x() = -l.dot(R.col(1));
  w_dot.y() = l.dot(R.col(0));
  // Differentiate r n = q c1 + psi_dot c2 (eq. 4.13, corrected).
  const YawTermRates kd = yawTermRates(k, w, f.yaw_rate);
  w_dot.z() = (w_dot.y() * k.c1 + w.y() * kd.c1_dot + f.yaw_acceleration * k.c2 +
               f.yaw_rate * kd.c2_dot - w.z() * kd.n_dot) /
              k.n;

  // Euler's equation with the full inertia (eq. 2.8) about the centre of mass, plus the thrust's moment
  // about it when a payload has moved it off O_B, and the allocation.
  const Eigen::Vector3d tau = vehicle.inertia * w_dot + w.cross(vehicle.inertia * w) +
                              vehicle.com_offset.cross(u1 * Eigen::Vector3d::UnitZ());

  out->position = f.position;
  out->velocity = f.velocity;
  out->R_W_B = R;
  out->omega_B = w;
  out->omega_dot_B = w_dot;
  out->thrust = u1;
  out->thrust_rate = u1_dot;
  out->thrust_acceleration = u1_ddot;
  out->torque_B = tau;
  out->rotor_forces = vehicle.rotorForcesFromWrench(u1, tau);
}

FlatMapStatus flatToState(const VehicleParams& vehicle, const FlatOutput& f, VehicleState* out, FlatAttitude* attitude) {
  if (!allFinite(f)) return FlatMapStatus::kNonFinite;
  FlatAttitude local;
  FlatAttitude& a = attitude != nullptr ? *attitude : local;
  const FlatMapStatus status = flatAttitude(vehicle, f.acceleration, std::cos(f.yaw), std::sin(f.yaw), &a);
  if (status != FlatMapStatus::kOk) return status;
  flatStateFromAttitude(vehicle, a, f, out);
  return FlatMapStatus::kOk;
}

FlatMapStatus stateToFlat(const VehicleParams& vehicle, const InverseFlatInput& in,
                          FlatOutput* out) {
  if (!in.position.allFinite() || !in.velocity.allFinite() || !in.R_W_B.allFinite() ||
      !in.omega_B.allFinite() || !std::isfinite(in.thrust) || !std::isfinite(in.thrust_rate) ||
      !std::isfinite(in.thrust_acceleration) || !in.torque_B.allFinite()) {
    return FlatMapStatus::kNonFinite;
  }
  if (!(in.thrust > kMinThrustAccel * vehicle.mass)) return FlatMapStatus::kThrustDirectionUndefined;
  const double m = vehicle.mass;
  const Eigen::Matrix3d& R = in.R_W_B;
  const Eigen::Vector3d z_b = R.col(2);
  const Eigen::Vector3d& w = in.omega_B;
  const Eigen::Vector3d w_W = R * w;

  FlatOutput f;
  f.position = in.position;
  f.velocity = in.velocity;
  f.acceleration = (in.thrust / m) * z_b - vehicle.gravity * Eigen::Vector3d::UnitZ();  // eq. 2.7
  const Eigen::Vector3d h = w_W.cross(z_b);  // z_B_dot
  f.jerk = (in.thrust * h + in.thrust_rate * z_b) / m;  // eq. 4.15 plus the u1_dot component

  if (!flatYawFromRotation(R, &f.yaw)) {
    return std::abs(R(2, 2)) > kMinCosRoll ? FlatMapStatus::kPitchSingular
                                           : FlatMapStatus::kRollSingular;
  }
  const YawTerms k = yawTerms(R, std::cos(f.yaw), std::sin(f.yaw));
  if (!(std::abs(k.c2) > kMinCosPitch)) return FlatMapStatus::kPitchSingular;
  f.yaw_rate = (w.z() * k.n - w.y() * k.c1) / k.c2;

  if (in.has_torque) {
    const Eigen::Vector3d w_dot =
        vehicle.inertia.ldlt().solve(in.torque_B - vehicle.com_offset.cross(in.thrust * Eigen::Vector3d::UnitZ()) -
                                     w.cross(vehicle.inertia * w));
    const YawTermRates kd = yawTermRates(k, w, f.yaw_rate);
    f.yaw_acceleration = (w_dot.z() * k.n + w.z() * kd.n_dot - w_dot.y() * k.c1 -
                          w.y() * kd.c1_dot - f.yaw_rate * kd.c2_dot) /
                         k.c2;
    // z_B_ddot = w_dot x z_B + w x (w x z_B); m s = u1'' z_B + 2 u1' z_B' + u1 z_B'' (eq. 4.9-4.11).
    const Eigen::Vector3d z_b_ddot = (R * w_dot).cross(z_b) + w_W.cross(h);
    f.snap = (in.thrust_acceleration * z_b + 2.0 * in.thrust_rate * h + in.thrust * z_b_ddot) / m;
  }
  *out = f;
  return FlatMapStatus::kOk;
}

FlatOutput centreOfMassOutput(const VehicleParams& vehicle, const FlatOutput& flat) {
  if (vehicle.com_offset.isZero(0.0)) return flat;
  VehicleState state;
  if (flatToState(vehicle, flat, &state) != FlatMapStatus::kOk) return flat;
  FlatOutput out = flat;
  out.position += state.R_W_B * vehicle.com_offset;
  out.velocity += state.R_W_B * state.omega_B.cross(vehicle.com_offset);
  return out;
}

FlatOutput bodyOriginOutput(const VehicleParams& vehicle, const FlatOutput& flat, const VehicleState& state) {
  if (vehicle.com_offset.isZero(0.0)) return flat;
  FlatOutput out = flat;
  out.position -= state.R_W_B * vehicle.com_offset;
  out.velocity -= state.R_W_B * state.omega_B.cross(vehicle.com_offset);
  return out;
}

}  // namespace quad_grasp_planner
