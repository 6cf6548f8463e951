// Scenario and vehicle YAML files (DESIGN.md sections 2 and 3) and trajectory export, ROS-free
// (yaml-cpp). Used by the plan_grasp CLI, which runs without a ROS master, and by the mission node.
#pragma once

#include <string>
#include <vector>

#include "quad_grasp_planner/grasp_planner.h"
#include "quad_grasp_planner/vehicle_params.h"

namespace quad_grasp_planner {

// Reads the `vehicle:` map of quad_bringup/config/vehicle.yaml. Every parameter is required: a
// missing or malformed one fails with its name in *why.
bool loadVehicleYaml(const std::string& path, VehicleParams* vehicle, std::string* why);

// One grasp of a scenario. `chained` is true when the entry gave no `initial` state: it starts where
// the previous grasp's plan ends (pick and place in sequence, thesis 7.5).
struct ScenarioGrasp {
  PlanRequest request;
  bool chained = false;
  bool place = false;  // `action: place`: open the gripper at the meeting point (default: pick)
  double start_time = 0.0;  // `start_time`: the maneuver starts at this sim time [s]; 0 = once planned
};

// The payload of a pick-and-place sequence: a pick departs holding `payload_mass` [kg], a place
// approaches (and opens) holding it.
void setPayload(double payload_mass, ScenarioGrasp* grasp);

// Reads a scenario: either the fields of one grasp at the top level, or a list `grasps:` of them
// (the first must give `initial`). Angles in rad, positions in m (DESIGN.md section 3).
bool loadScenarioYaml(const std::string& path, std::vector<ScenarioGrasp>* grasps, std::string* why);

// The flat state at the end of a plan, as the next chained grasp's initial state.
FlatBoundary planEndState(const PlanResult& plan);

// Where tools find files by name, without depending on the package that ships them (quad_bringup
// exports both variables through a catkin environment hook): `name` as given when it is a path (has a
// '/' or ends in .yaml), else <dir>/<name>.yaml of the first directory of $QUAD_GRASP_SCENARIO_PATH
// (colon-separated) that has it; the vehicle file is $QUAD_GRASP_VEHICLE_FILE. False, with why.
bool resolveScenarioFile(const std::string& name, std::string* path, std::string* why);
bool defaultVehicleFile(std::string* path, std::string* why);

// Writes plan.samples as CSV (one row per sample, header row) or JSON (summary + points), chosen by
// the file extension (.csv / .json).
bool writeTrajectory(const std::string& path, const PlanResult& plan, std::string* why);

}  // namespace quad_grasp_planner
