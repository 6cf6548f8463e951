#include "quad_grasp_planner/model_ros_conversions.h"

#include <ros/param.h>
#include <ros/console.h>

#include <algorithm>
#include <cmath>

namespace quad_grasp_planner {

bool readNumbers(const ParamSource& pnh, std::initializer_list<NumberParam> keys, std::string* why) {
  for (const NumberParam& k : keys) {
    if (pnh.hasParam(k.name) && !pnh.getParam(k.name, *k.value)) {
      *why = pnh.resolveName(k.name) + " must be a number";
      return false;
    }
  }
  return true;
}

bool readIntegers(const ParamSource& pnh, std::initializer_list<IntegerParam> keys, std::string* why) {
  for (const IntegerParam& k : keys) {
    if (!pnh.hasParam(k.name)) continue;
    double v = 0.0;
    if (!pnh.getParam(k.name, v) || v != std::floor(v) || v < k.min || v > k.max) {
      *why = pnh.resolveName(k.name) + " must be an integer in [" + std::to_string(k.min) + ", " +
             std::to_string(k.max) + "]";
      return false;
    }
    *k.value = static_cast<long>(v);
  }
  return true;
}

bool readVector3(const ParamSource& pnh, const std::string& name, Eigen::Vector3d* value, std::string* why) {
  if (!pnh.hasParam(name)) return true;
  std::vector<double> v;
  if (!pnh.getParam(name, v) || v.size() != 3) {
    *why = pnh.resolveName(name) + " must be a list of 3 numbers";
    return false;
  }
  *value = Eigen::Vector3d(v[0], v[1], v[2]);
  return true;
}

std::vector<std::string> warnUnknownKeys(const ParamSource& pnh, const std::set<std::string>& known,
                                         const char* node) {
  std::vector<std::string> names, unknown;
  names = pnh.names();
  const std::string prefix = pnh.getNamespace() + "/";
  for (const std::string& name : names) {
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string key = name.substr(prefix.size());
    if (known.count(key) || std::find(unknown.begin(), unknown.end(), key) != unknown.end()) continue;
    unknown.push_back(key);
    ROS_WARN("%s: unknown parameter %s%s (misspelled? it is ignored)", node, prefix.c_str(), key.c_str());
  }
  return unknown;
}

std::string vehicleNamespace(const ParamSource& nh) {
  // What ros::NodeHandle::searchParam does, written out: it misses a key at the root from "/".
  std::string ns = nh.getNamespace();
  while (true) {
    const std::string candidate = (ns == "/" ? std::string() : ns) + "/vehicle";
    if (nh.hasParam(candidate)) return candidate;
    if (ns == "/" || ns.empty()) return std::string();
    const size_t slash = ns.rfind('/');
    ns = slash == 0 || slash == std::string::npos ? "/" : ns.substr(0, slash);
  }
}

}  // namespace quad_grasp_planner
