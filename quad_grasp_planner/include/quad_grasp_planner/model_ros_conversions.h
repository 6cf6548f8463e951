// ROS conversions of the vehicle model alone, and the parameter helpers every node reads its
// parameters with (library quad_grasp_planner_model_ros: no planner, no NLopt): what the controller's,
// the simulator's and the mission's nodes need of the planner package.
//
// Parameters are read the same way in every node of the suite: numbers and 3-vectors that are set keep
// their meaning, a key that is set with the wrong type is an error naming it, a key the node does not
// know is warned about (a misspelling would otherwise keep the default silently), and the vehicle's
// parameters are found where the launch files load them once (/vehicle).
#pragma once

#include <geometry_msgs/Point.h>
#include <geometry_msgs/Vector3.h>
#include <quad_grasp_msgs/TrajectoryPoint.h>
#include <ros/node_handle.h>

#include <Eigen/Core>
#include <initializer_list>
#include <set>
#include <string>
#include <vector>

#include "quad_grasp_planner/param_source.h"
#include "quad_grasp_planner/trajectory_sample.h"
#include "quad_grasp_planner/vehicle_params.h"

namespace quad_grasp_planner {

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
