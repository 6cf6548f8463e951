// Where a node reads its parameters from: the master (through a ros::NodeHandle, which converts to a
// ParamSource implicitly), or a dump of what a launch would set (`roslaunch --dump-params`: every
// parameter's absolute name and value), read without a master. The in-process pipeline (quad_bringup's
// fly_in_process) reads the same launch's values through the same loaders as the nodes that way.
// Method names and semantics are ros::NodeHandle's: relative names resolve under the namespace, names
// starting with '/' are absolute, a number read as double may be an integer.
#pragma once

#include <XmlRpcValue.h>
#include <ros/node_handle.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace quad_grasp_planner {

class ParamSource {
 public:
  // The master, seen from nh's namespace.
  ParamSource(const ros::NodeHandle& nh);  // NOLINT(google-explicit-constructor): every loader takes either
  // A dump read by loadParamDump(), seen from the absolute namespace `ns` ("/" for the root).
  ParamSource(std::shared_ptr<const XmlRpc::XmlRpcValue> dump, std::shared_ptr<const std::vector<std::string>> names,
              const std::string& ns);

  std::string getNamespace() const;
  std::string resolveName(const std::string& key) const;
  bool hasParam(const std::string& key) const;
  bool getParam(const std::string& key, XmlRpc::XmlRpcValue& value) const;
  bool getParam(const std::string& key, double& value) const;
  bool getParam(const std::string& key, bool& value) const;
  bool getParam(const std::string& key, std::string& value) const;
  bool getParam(const std::string& key, std::vector<double>& value) const;
  bool getParam(const std::string& key, std::vector<std::string>& value) const;
  // The absolute names of every parameter set (ros::param::getParamNames).
  std::vector<std::string> names() const;
  // The same parameters seen from namespace `ns` (relative to this one unless absolute), as
  // ros::NodeHandle(nh, ns) would.
  ParamSource at(const std::string& ns) const;

 private:
  std::optional<ros::NodeHandle> nh_;
  std::shared_ptr<const XmlRpc::XmlRpcValue> dump_;
  std::shared_ptr<const std::vector<std::string>> names_;
  std::string ns_;
  const XmlRpc::XmlRpcValue* find(const std::string& key) const;
};

// Reads the YAML `roslaunch --dump-params <launch> [args]` prints (a map from absolute parameter names to
// values) as a parameter tree; the root's view, or nothing with the reason in *why.
std::optional<ParamSource> loadParamDump(const std::string& path, std::string* why);

}  // namespace quad_grasp_planner
