// One sample of a planned trajectory: phase, flat outputs, the full state the flat map gives, and the
// gripper and target positions. Part of the vehicle-model library (no planner, no NLopt), so the
// controller can use it.
#pragma once

#include <Eigen/Core>

#include "quad_grasp_planner/flat_map.h"

namespace quad_grasp_planner {

enum class Phase { kApproach = 0, kGrasp = 1, kDepart = 2 };

struct TrajectorySample {
  double time = 0.0;  // from the start of the plan [s]
  Phase phase = Phase::kApproach;
  FlatOutput flat;
  VehicleState state;
  Eigen::Vector3d gripper_position = Eigen::Vector3d::Zero();  // r_G [m]
  Eigen::Vector3d target_position = Eigen::Vector3d::Zero();   // r_T [m]
};

}  // namespace quad_grasp_planner
