// Request validation of the planner (GraspPlanner::validate): every field finite and within physical
// bounds, the boundary states flyable, with a message that names the field, its value and the bound.
#include <cmath>
#include <sstream>

#include "quad_grasp_planner/grasp_planner.h"

namespace quad_grasp_planner {
namespace {

constexpr double kMaxPosition = 1000.0;     // |r| limit on every position [m]
constexpr double kMaxVelocity = 30.0;       // [m/s]
constexpr double kMaxAcceleration = 50.0;   // [m/s^2]
constexpr double kMaxJerk = 500.0;          // [m/s^3]
constexpr double kMaxYawRate = 20.0;        // [rad/s]
constexpr double kMaxYaw = 1000.0;          // unwrapped yaw magnitude [rad]
std::string checkVector(const char* name, const Eigen::Vector3d& v, double limit, const char* unit) {
  std::ostringstream s;
  if (!v.allFinite()) {
    s << name << " is not finite (" << v.transpose() << ")";
  } else if (v.norm() > limit) {
    s << name << " has magnitude " << v.norm() << " " << unit << ", above the accepted " << limit << " "
      << unit;
  }
  return s.str();
}

std::string checkBoundary(const char* which, const FlatBoundary& b) {
  const std::string w(which);
  std::string why;
  if (!(why = checkVector((w + ".position").c_str(), b.position, kMaxPosition, "m")).empty()) return why;
  if (!(why = checkVector((w + ".velocity").c_str(), b.velocity, kMaxVelocity, "m/s")).empty()) return why;
  if (!(why = checkVector((w + ".acceleration").c_str(), b.acceleration, kMaxAcceleration, "m/s^2")).empty()) {
    return why;
  }
  if (!(why = checkVector((w + ".jerk").c_str(), b.jerk, kMaxJerk, "m/s^3")).empty()) return why;
  std::ostringstream s;
  if (!std::isfinite(b.yaw) || std::abs(b.yaw) > kMaxYaw) {
    s << w << ".yaw = " << b.yaw << " rad is not a usable yaw";
  } else if (!std::isfinite(b.yaw_rate) || std::abs(b.yaw_rate) > kMaxYawRate) {
    s << w << ".yaw_rate = " << b.yaw_rate << " rad/s is outside [-" << kMaxYawRate << ", "
      << kMaxYawRate << "]";
  }
  return s.str();
}

}  // namespace

std::string GraspPlanner::validate(const PlanRequest& req) const {
  const std::string vehicle_problem = vehicle_.validate();
  if (!vehicle_problem.empty()) return "vehicle parameters: " + vehicle_problem;
  std::string why;
  if (!(why = checkBoundary("initial", req.initial)).empty()) return why;
  if (!(why = checkBoundary("final", req.final)).empty()) return why;
  if (!(why = checkVector("target_position", req.target_position, kMaxPosition, "m")).empty()) return why;
  if (!(why = checkVector("target_velocity", req.target_velocity, kMaxVelocity, "m/s")).empty()) return why;
  std::ostringstream s;
  if (!std::isfinite(req.time_budget)) return "time_budget must be finite (<= 0: the planner's)";
  if (!(req.max_tilt <= M_PI)) {
    s << "max_tilt = " << req.max_tilt << " rad must be at most pi (<= 0: the planner's)";
    return s.str();
  }
  if (!std::isfinite(req.depart_duration_guess) || req.depart_duration_guess > 1e3) {
    return "depart_duration_guess must be finite and at most 1000 s";
  }
  if (!req.depart_guess.empty()) {
    const std::string bad = req.depart_guess.validate();
    if (!bad.empty()) return "depart_guess: " + bad;
  }
  if (!std::isfinite(req.grasp_time_guess) || req.grasp_time_guess > 1e3) {
    s << "grasp_time_guess = " << req.grasp_time_guess << " s must be finite and at most 1000 s";
    return s.str();
  }
  const PlanMode mode = req.mode;
  if (req.extra_control_points < -1 || req.extra_control_points > TransferTrajectory::kMaxExtraControlPoints) {
    s << "extra_control_points = " << req.extra_control_points << " is outside [-1, "
      << TransferTrajectory::kMaxExtraControlPoints << "] (0: the planner's setting, -1: none)";
    return s.str();
  }
  if (!std::isfinite(req.sample_period) || (req.sample_period > 0.0 && (req.sample_period < 1e-4 ||
                                                                        req.sample_period > 1.0))) {
    s << "sample_period = " << req.sample_period << " s is outside [0.0001, 1] s (<= 0 means 0.01 s)";
    return s.str();
  }
  if (!std::isfinite(req.min_grasp_duration) || req.min_grasp_duration > options_.max_grasp_duration) {
    s << "min_grasp_duration = " << req.min_grasp_duration << " s is above the planner's maximum closure "
      << "duration " << options_.max_grasp_duration << " s (<= 0 means the vehicle default)";
    return s.str();
  }
  for (const auto& [name, m] : {std::pair<const char*, double>{"approach_payload_mass", req.approach_payload_mass},
                                {"depart_payload_mass", req.depart_payload_mass}}) {
    if (!std::isfinite(m) || m < 0.0) {
      s << name << " = " << m << " kg must be finite and >= 0";
      return s.str();
    }
    const std::string loaded = vehicle_.withPayload(m).validate();
    if (!loaded.empty()) {
      s << "with " << name << " = " << m << " kg held: " << loaded;
      return s.str();
    }
  }
  // Boundary states must be flyable: thrust direction defined and rotor forces within limits.
  for (const auto& [name, b, m] :
       {std::tuple<const char*, const FlatBoundary*, double>{
            "initial", &req.initial, mode == PlanMode::kTransfer ? req.depart_payload_mass : req.approach_payload_mass},
        {"final", &req.final, req.depart_payload_mass}}) {
    VehicleState state;
    const FlatMapStatus status = flatToState(limits_.withPayload(m), b->toFlatOutput(), &state);
    if (status != FlatMapStatus::kOk) {
      s << name << " state is singular for the flat map: " << toString(status);
      return s.str();
    }
    const double lo = state.rotor_forces.minCoeff(), hi = state.rotor_forces.maxCoeff();
    if (lo < limits_.min_rotor_force - 1e-9 || hi > limits_.max_rotor_force + 1e-9) {
      s << name << " state needs rotor forces in [" << lo << ", " << hi << "] N, outside the vehicle's limits ["
        << limits_.min_rotor_force << ", " << limits_.max_rotor_force << "] N";
      return s.str();
    }
    if (lo < vehicle_.min_rotor_force - 1e-9 || hi > vehicle_.max_rotor_force + 1e-9) {
      s << name << " state needs rotor forces in [" << lo << ", " << hi << "] N, within the vehicle's limits ["
        << limits_.min_rotor_force << ", " << limits_.max_rotor_force << "] N but inside the "
        << options_.rotor_force_margin << " N planning margin";
      return s.str();
    }
  }
  if (mode == PlanMode::kLocal || mode == PlanMode::kFixed) {
    const ClosureParams& g = req.guess;
    if (!std::isfinite(g.zeta) || !std::isfinite(g.xi) || !std::isfinite(g.xi_rate) ||
        !std::isfinite(g.duration)) {
      return "guess has a non-finite parameter";
    }
    if (!(g.duration > 0.0) || g.duration > options_.max_grasp_duration) {
      s << "guess.duration = " << g.duration << " s is outside (0, " << options_.max_grasp_duration << "] s";
      return s.str();
    }
    const bool contradicts = (req.closure_class == ClassChoice::kHorizontal && g.closure_class != ClosureClass::kHorizontal) ||
                             (req.closure_class == ClassChoice::kVertical && g.closure_class != ClosureClass::kVertical);
    if (contradicts) {
      s << "closure_class '" << toString(req.closure_class) << "' contradicts guess.closure_class '"
        << toString(g.closure_class) << "'";
      return s.str();
    }
  }
  return "";
}

}  // namespace quad_grasp_planner
