// Scenario / vehicle YAML (DESIGN.md sections 2-3) and CSV / JSON trajectory export.
#include "quad_grasp_planner/scenario_io.h"

#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <regex>
#include <sstream>

namespace quad_grasp_planner {
namespace {

class ParseError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

double scalar(const YAML::Node& node, const std::string& name) {
  if (!node) throw ParseError("missing '" + name + "'");
  try {
    return node.as<double>();
  } catch (const YAML::Exception&) {
    throw ParseError("'" + name + "' is not a number");
  }
}

double scalarOr(const YAML::Node& parent, const char* key, double fallback, const std::string& prefix) {
  return parent[key] ? scalar(parent[key], prefix + key) : fallback;
}

Eigen::Vector3d vector3(const YAML::Node& node, const std::string& name) {
  if (!node) throw ParseError("missing '" + name + "'");
  if (!node.IsSequence() || node.size() != 3) throw ParseError("'" + name + "' must be a list of 3 numbers");
  return Eigen::Vector3d(scalar(node[0], name + "[0]"), scalar(node[1], name + "[1]"),
                         scalar(node[2], name + "[2]"));
}

Eigen::Vector3d vector3Or(const YAML::Node& parent, const char* key, const std::string& prefix) {
  return parent[key] ? vector3(parent[key], prefix + key) : Eigen::Vector3d::Zero();
}

FlatBoundary flatState(const YAML::Node& node, const std::string& name) {
  if (!node.IsMap()) throw ParseError("'" + name + "' must be a map with at least 'position'");
  FlatBoundary b;
  b.position = vector3(node["position"], name + ".position");
  b.velocity = vector3Or(node, "velocity", name + ".");
  b.acceleration = vector3Or(node, "acceleration", name + ".");
  b.jerk = vector3Or(node, "jerk", name + ".");
  b.yaw = scalarOr(node, "yaw", 0.0, name + ".");
  b.yaw_rate = scalarOr(node, "yaw_rate", 0.0, name + ".");
  return b;
}

std::string text(const YAML::Node& node, const std::string& fallback) {
  return node ? node.as<std::string>() : fallback;
}

// Parses one grasp entry (the first must give `initial`).
ScenarioGrasp grasp(const YAML::Node& node, const std::string& prefix, bool first) {
  ScenarioGrasp g;
  PlanRequest& r = g.request;
  if (node["initial"]) {
    r.initial = flatState(node["initial"], prefix + "initial");
  } else if (first) {
    throw ParseError("missing '" + prefix + "initial'");
  } else {
    g.chained = true;
  }
  const std::string action = text(node["action"], "pick");
  if (action != "pick" && action != "place") {
    throw ParseError("'" + prefix + "action' is '" + action + "' (expected pick or place)");
  }
  g.place = action == "place";
  g.start_time = scalarOr(node, "start_time", 0.0, prefix);
  if (!(g.start_time >= 0.0)) throw ParseError("'" + prefix + "start_time' must be >= 0 s");
  r.final = flatState(node["final"], prefix + "final");
  const YAML::Node target = node["target"];
  if (!target) throw ParseError("missing '" + prefix + "target'");
  r.target_position = vector3(target["position"], prefix + "target.position");
  r.target_velocity = vector3Or(target, "velocity", prefix + "target.");
  // `motion` and `velocity_random_walk` are what the simulated target really does: the simulator reads
  // them, the planner is not told.
  const std::string meeting = text(target["meeting"], "fixed");
  if (!parseMeeting(meeting, &r.meeting)) {
    throw ParseError("'" + prefix + "target.meeting' is '" + meeting + "' (expected fixed or free)");
  }
  const std::string closure_class = text(node["closure_class"], "auto"), mode = text(node["mode"], "global");
  if (!parseClassChoice(closure_class, &r.closure_class)) {
    throw ParseError("'" + prefix + "closure_class' is '" + closure_class + "' (expected auto, horizontal or vertical)");
  }
  if (!parsePlanMode(mode, &r.mode) || r.mode == PlanMode::kTransfer) {
    throw ParseError("'" + prefix + "mode' is '" + mode + "' (expected global, local or fixed)");
  }
  r.min_grasp_duration = scalarOr(node, "min_grasp_duration", 0.0, prefix);
  r.sample_period = scalarOr(node, "sample_period", 0.0, prefix);
  const YAML::Node guess = node["guess"];
  if (guess) {
    const std::string cls = text(guess["closure_class"], "horizontal");
    if (!parseClosureClass(cls, &r.guess.closure_class)) {
      throw ParseError("'" + prefix + "guess.closure_class' is '" + cls + "' (expected horizontal or vertical)");
    }
    r.guess.zeta = scalarOr(guess, "zeta", 0.0, prefix + "guess.");
    r.guess.xi = scalarOr(guess, "xi", 0.0, prefix + "guess.");
    r.guess.xi_rate = scalarOr(guess, "xi_rate", 0.0, prefix + "guess.");
    r.guess.duration = scalarOr(guess, "duration", 0.1, prefix + "guess.");
    r.guess.direction = static_cast<int>(scalarOr(guess, "direction", 1.0, prefix + "guess."));
  } else if (r.mode != PlanMode::kGlobal) {
    throw ParseError("mode '" + mode + "' needs a '" + prefix + "guess'");
  }
  return g;
}

}  // namespace

bool loadVehicleYaml(const std::string& path, VehicleParams* vehicle, std::string* why) {
  if (!std::ifstream(path)) {
    *why = "cannot open '" + path + "'";
    return false;
  }
  try {
    const YAML::Node root = YAML::LoadFile(path);
    const YAML::Node v = root["vehicle"];
    if (!v) throw ParseError("no 'vehicle' map");
    VehicleParams p;
    p.mass = scalar(v["mass"], "vehicle.mass");
    const YAML::Node j = v["inertia"];
    if (!j || !j.IsSequence() || j.size() != 9) throw ParseError("'vehicle.inertia' must be a list of 9 numbers");
    for (int i = 0; i < 9; ++i) p.inertia(i / 3, i % 3) = scalar(j[i], "vehicle.inertia");
    p.arm_length = scalar(v["arm_length"], "vehicle.arm_length");
    p.drag_to_thrust = scalar(v["drag_to_thrust"], "vehicle.drag_to_thrust");
    p.min_rotor_force = scalar(v["min_rotor_force"], "vehicle.min_rotor_force");
    p.max_rotor_force = scalar(v["max_rotor_force"], "vehicle.max_rotor_force");
    p.gripper_azimuth = scalar(v["gripper_azimuth"], "vehicle.gripper_azimuth");
    p.gripper_zenith = scalar(v["gripper_zenith"], "vehicle.gripper_zenith");
    p.gripper_radius = scalar(v["gripper_radius"], "vehicle.gripper_radius");
    p.min_grasp_duration = scalar(v["min_grasp_duration"], "vehicle.min_grasp_duration");
    p.gravity = scalar(v["gravity"], "vehicle.gravity");
    const std::string invalid = p.validate();
    if (!invalid.empty()) throw ParseError(invalid);
    *vehicle = p;
    return true;
  } catch (const ParseError& e) {
    *why = path + ": " + e.what();
  } catch (const YAML::Exception& e) {
    *why = path + ": " + e.what();
  }
  return false;
}

bool loadScenarioYaml(const std::string& path, std::vector<ScenarioGrasp>* grasps, std::string* why) {
  if (!std::ifstream(path)) {
    *why = "cannot open '" + path + "'";
    return false;
  }
  try {
    const YAML::Node root = YAML::LoadFile(path);
    std::vector<ScenarioGrasp> out;
    if (root["grasps"]) {
      const YAML::Node list = root["grasps"];
      if (!list.IsSequence() || list.size() == 0) throw ParseError("'grasps' must be a non-empty list");
      for (size_t i = 0; i < list.size(); ++i) {
        out.push_back(grasp(list[i], "grasps[" + std::to_string(i) + "].", i == 0));
      }
    } else {
      out.push_back(grasp(root, "", true));
    }
    *grasps = out;
    return true;
  } catch (const ParseError& e) {
    *why = path + ": " + e.what();
  } catch (const YAML::Exception& e) {
    *why = path + ": " + e.what();
  }
  return false;
}

void setPayload(double payload_mass, ScenarioGrasp* grasp) {
  grasp->request.approach_payload_mass = grasp->place ? payload_mass : 0.0;
  grasp->request.depart_payload_mass = grasp->place ? 0.0 : payload_mass;
}

FlatBoundary planEndState(const PlanResult& plan) {
  return FlatBoundary::fromFlatOutput(plan.depart.evaluate(plan.depart_duration));
}

bool writeTrajectory(const std::string& path, const PlanResult& plan, std::string* why) {
  const bool json = path.size() >= 5 && path.compare(path.size() - 5, 5, ".json") == 0;
  const bool csv = path.size() >= 4 && path.compare(path.size() - 4, 4, ".csv") == 0;
  if (!json && !csv) {
    *why = "output '" + path + "' must end in .csv or .json";
    return false;
  }
  std::ofstream out(path);
  if (!out) {
    *why = "cannot write '" + path + "'";
    return false;
  }
  out << std::setprecision(10);
  const auto row = [&](const TrajectorySample& s, const char* sep) {
    const Eigen::Quaterniond q(s.state.R_W_B);
    const double values[] = {s.time, double(static_cast<int>(s.phase)), s.flat.position.x(), s.flat.position.y(),
                             s.flat.position.z(), s.flat.velocity.x(), s.flat.velocity.y(), s.flat.velocity.z(),
                             s.flat.acceleration.x(), s.flat.acceleration.y(), s.flat.acceleration.z(),
                             s.flat.yaw, q.w(), q.x(), q.y(), q.z(), s.state.thrust,
                             s.state.rotor_forces(0), s.state.rotor_forces(1), s.state.rotor_forces(2),
                             s.state.rotor_forces(3), s.gripper_position.x(), s.gripper_position.y(),
                             s.gripper_position.z(), s.target_position.x(), s.target_position.y(),
                             s.target_position.z()};
    for (size_t i = 0; i < sizeof(values) / sizeof(values[0]); ++i) out << (i ? sep : "") << values[i];
  };
  const char* columns =
      "t,phase,x,y,z,vx,vy,vz,ax,ay,az,yaw,qw,qx,qy,qz,thrust,f1,f2,f3,f4,gx,gy,gz,tx,ty,tz";
  if (csv) {
    out << columns << "\n";
    for (const TrajectorySample& s : plan.samples) {
      row(s, ",");
      out << "\n";
    }
  } else {
    out << "{\n  \"closure_class\": \"" << toString(plan.closure.closure_class) << "\",\n"
        << "  \"zeta\": " << plan.closure.zeta << ", \"xi\": " << plan.closure.xi
        << ", \"xi_rate\": " << plan.closure.xi_rate << ", \"direction\": " << plan.closure.direction << ",\n"
        << "  \"grasp_time\": " << plan.graspTime() << ", \"grasp_duration\": " << plan.grasp_duration
        << ", \"duration\": " << plan.totalDuration() << ",\n"
        << "  \"planning_time\": " << plan.planning_time << ",\n"
        << "  \"columns\": [\"" << std::regex_replace(columns, std::regex(","), "\", \"") << "\"],\n"
        << "  \"points\": [\n";
    for (size_t i = 0; i < plan.samples.size(); ++i) {
      out << "    [";
      row(plan.samples[i], ", ");
      out << (i + 1 < plan.samples.size() ? "],\n" : "]\n");
    }
    out << "  ]\n}\n";
  }
  if (!out) {
    *why = "error while writing '" + path + "'";
    return false;
  }
  return true;
}

bool resolveScenarioFile(const std::string& name, std::string* path, std::string* why) {
  if (name.find('/') != std::string::npos || name.find(".yaml") != std::string::npos) {
    *path = name;
    return true;
  }
  const char* search = std::getenv("QUAD_GRASP_SCENARIO_PATH");
  std::stringstream dirs(search != nullptr ? search : "");
  for (std::string dir; std::getline(dirs, dir, ':');) {
    const std::string candidate = dir + "/" + name + ".yaml";
    if (!dir.empty() && std::ifstream(candidate).good()) {
      *path = candidate;
      return true;
    }
  }
  *why = "no scenario " + name + ".yaml in $QUAD_GRASP_SCENARIO_PATH (" + (search != nullptr ? search : "unset") +
         "): pass a path, or source the workspace's devel/setup.bash (quad_bringup exports its scenarios/ there)";
  return false;
}

bool defaultVehicleFile(std::string* path, std::string* why) {
  const char* file = std::getenv("QUAD_GRASP_VEHICLE_FILE");
  if (file == nullptr || *file == '\0') {
    *why = "no vehicle file given and $QUAD_GRASP_VEHICLE_FILE is unset (source the workspace's devel/setup.bash: "
           "quad_bringup exports its config/vehicle.yaml)";
    return false;
  }
  *path = file;
  return true;
}

}  // namespace quad_grasp_planner
