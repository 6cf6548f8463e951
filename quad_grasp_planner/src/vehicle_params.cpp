// Vehicle parameters and force-form rotor allocation (thesis eq. 2.6 and ch. 7; DESIGN.md section 2).
#include "quad_grasp_planner/vehicle_params.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <sstream>

namespace quad_grasp_planner {
namespace {

std::string describe(const char* name, double value, const char* requirement) {
  std::ostringstream s;
  s << name << " = " << value << " is invalid: " << requirement;
  return s.str();
}

}  // namespace

std::string VehicleParams::validate() const {
  const struct {
    const char* name;
    double value;
  } scalars[] = {{"mass", mass},
                 {"arm_length", arm_length},
                 {"drag_to_thrust", drag_to_thrust},
                 {"min_rotor_force", min_rotor_force},
                 {"max_rotor_force", max_rotor_force},
                 {"gripper_azimuth", gripper_azimuth},
                 {"gripper_zenith", gripper_zenith},
                 {"gripper_radius", gripper_radius},
                 {"min_grasp_duration", min_grasp_duration},
                 {"gravity", gravity}};
  for (const auto& s : scalars) {
    if (!std::isfinite(s.value)) return describe(s.name, s.value, "must be finite");
  }
  if (!inertia.allFinite()) return "inertia has a non-finite entry";
  if (!com_offset.allFinite()) return "com_offset has a non-finite entry";
  if (mass <= 0.0) return describe("mass", mass, "must be > 0 kg");
  if (arm_length <= 0.0) return describe("arm_length", arm_length, "must be > 0 m");
  if (drag_to_thrust <= 0.0) return describe("drag_to_thrust", drag_to_thrust, "must be > 0 m");
  if (gravity <= 0.0) return describe("gravity", gravity, "must be > 0 m/s^2");
  if (gripper_radius <= 0.0) return describe("gripper_radius", gripper_radius, "must be > 0 m");
  if (gripper_zenith < 0.0 || gripper_zenith > M_PI) {
    return describe("gripper_zenith", gripper_zenith, "must lie in [0, pi] rad");
  }
  if (min_grasp_duration <= 0.0) {
    return describe("min_grasp_duration", min_grasp_duration, "must be > 0 s");
  }
  if (min_rotor_force < 0.0) {
    return describe("min_rotor_force", min_rotor_force, "must be >= 0 N (rotors cannot reverse)");
  }
  if (max_rotor_force <= min_rotor_force) {
    std::ostringstream s;
    s << "max_rotor_force = " << max_rotor_force << " N must exceed min_rotor_force = "
      << min_rotor_force << " N";
    return s.str();
  }
  const double hover_force = mass * gravity / 4.0;
  if (hover_force >= max_rotor_force || hover_force <= min_rotor_force) {
    std::ostringstream s;
    s << "the vehicle cannot hover: m g / 4 = " << hover_force << " N per rotor is outside the rotor "
      << "force range (" << min_rotor_force << ", " << max_rotor_force << ") N";
    return s.str();
  }
  if (!inertia.isApprox(inertia.transpose(), 1e-9)) return "inertia must be symmetric";
  Eigen::LDLT<Eigen::Matrix3d> ldlt(inertia);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive() || (ldlt.vectorD().array() <= 0.0).any()) {
    return "inertia must be positive definite";
  }
  return "";
}

Eigen::Vector3d VehicleParams::gripperOffsetBody() const {
  return gripper_radius * Eigen::Vector3d(std::sin(gripper_zenith) * std::cos(gripper_azimuth),
                                          std::sin(gripper_zenith) * std::sin(gripper_azimuth),
                                          std::cos(gripper_zenith));
}

VehicleParams VehicleParams::withPayload(double payload_mass) const {
  if (!(payload_mass > 0.0)) return *this;
  const auto point = [](double m, const Eigen::Vector3d& r) {
    return Eigen::Matrix3d(m * (r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose()));
  };
  VehicleParams loaded = *this;
  const Eigen::Vector3d r_g = gripperOffsetBody();
  loaded.mass = mass + payload_mass;
  loaded.com_offset = (mass * com_offset + payload_mass * r_g) / loaded.mass;
  loaded.inertia = inertia + point(mass, com_offset - loaded.com_offset) + point(payload_mass, r_g - loaded.com_offset);
  return loaded;
}

Eigen::Matrix4d VehicleParams::allocationMatrix() const {
  const double l = arm_length, c = drag_to_thrust;
  Eigen::Matrix4d a;
  a << 1.0, 1.0, 1.0, 1.0,  //
      0.0, l, 0.0, -l,      //
      -l, 0.0, l, 0.0,      //
      c, -c, c, -c;
  return a;
}

Eigen::Vector4d VehicleParams::wrenchFromRotorForces(const Eigen::Vector4d& forces) const {
  return allocationMatrix() * forces;
}

Eigen::Vector4d rotorSpeedsFromForces(const Eigen::Vector4d& forces, double thrust_coefficient) {
  return (forces.array().max(0.0) / thrust_coefficient).sqrt().matrix();
}

}  // namespace quad_grasp_planner
