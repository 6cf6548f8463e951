// ROS conversions of the vehicle model alone, and the parameter helpers every node reads its
// parameters with (library quad_grasp_planner_model_ros: no planner, no NLopt): what the controller's,
// the simulator's and the mission's nodes need of the planner package.
//
// Parameters are read the same way in every node of the suite: numbers and 3-vectors that are set keep
// their meaning, a key that is set with the wrong type is an error naming it, a key the node does not
// know is warned about (a misspelling would otherwise keep the default silently), and the vehicle's
// parameters are found where the launch files load them once (/vehicle). Every reader takes a
// ParamSource: the master's parameters, or a launch's dump of them read without a master.
#pragma once

#include <geometry_msgs/Point.h>
#include <geometry_msgs/Vector3.h>
#include <quad_grasp_msgs/TrajectoryPoint.h>
#include <XmlRpcValue.h>
#include <ros/node_handle.h>

#include <Eigen/Core>
#include <initializer_list>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "quad_grasp_planner/trajectory_sample.h"
#include "quad_grasp_planner/vehicle_params.h"

namespace quad_grasp_planner {

// ---- where parameters come from
// Where a node reads its parameters from: the master (through a ros::NodeHandle, which converts to a
// ParamSource implicitly), or a dump of what a launch would set (`roslaunch --dump-params`: every
// parameter's absolute name and value), read without a master. The in-process pipeline (quad_bringup's
// fly_in_process) reads the same launch's values through the same loaders as the nodes that way.
// Method names and semantics are ros::NodeHandle's: relative names resolve under the namespace, names
// starting with '/' are absolute, a number read as double may be an integer.
class ParamSource {
 public:
  // The master, seen from nh's namespace.
  ParamSource(const ros::NodeHandle& nh);  // NOLINT(google-explicit-constructor): a NodeHandle passes where a loader takes this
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

Eigen::Vector3d toEigen(const geometry_msgs::Point& p);
Eigen::Vector3d toEigen(const geometry_msgs::Vector3& v);
geometry_msgs::Point toPointMsg(const Eigen::Vector3d& p);
geometry_msgs::Vector3 toVector3Msg(const Eigen::Vector3d& v);

quad_grasp_msgs::TrajectoryPoint toMsg(const TrajectorySample& sample);

// Reads the vehicle parameters (quad_bringup/config/vehicle.yaml) from the nearest `vehicle` map at or
// above nh's namespace (vehicleNamespace(): the launch files load it once, at /vehicle). Every entry is
// required: false, with the missing or invalid parameter's name in *why.
bool loadVehicleParams(const ParamSource& nh, VehicleParams* vehicle, std::string* why);

// ---- parameters
struct NumberParam {
  const char* name;  // relative to the node handle, e.g. "rate" or "mocap/rate"
  double* value;     // kept when the key is not set
};

// Reads each key that is set; false, with the key's full name in *why, for one that is set but is
// not a number (integers are accepted).
bool readNumbers(const ParamSource& pnh, std::initializer_list<NumberParam> keys, std::string* why);
struct IntegerParam {
  const char* name;
  long* value;  // kept when the key is not set
  long min, max;
};
// Reads each key that is set; false, with the key's full name and range in *why, for one that is set
// but is not an integer (2 and 2.0 are) within [min, max].
bool readIntegers(const ParamSource& pnh, std::initializer_list<IntegerParam> keys, std::string* why);
// A list of 3 numbers at `name`, if set; false (with why) when set but not such a list.
bool readVector3(const ParamSource& pnh, const std::string& name, Eigen::Vector3d* value, std::string* why);

// The keys set under pnh's namespace that are not in `known` (relative names, "mocap/rate" for a
// nested key); each is logged once as a warning naming `node`. Returns them, in the master's order.
std::vector<std::string> warnUnknownKeys(const ParamSource& pnh, const std::set<std::string>& known,
                                         const char* node);

// The absolute name of the `vehicle` parameter map seen from nh: nh's namespace, then each parent
// up to the root (as ros::NodeHandle::searchParam would). Empty when there is none.
std::string vehicleNamespace(const ParamSource& nh);

}  // namespace quad_grasp_planner
