// Simulator types <-> ROS messages and parameters (the one ROS-facing file of quad_sim_ode).
#pragma once

#include <geometry_msgs/PoseStamped.h>
#include <nav_msgs/Odometry.h>
#include <quad_grasp_msgs/LockstepAck.h>
#include <ros/node_handle.h>

#include "quad_grasp_planner/model_ros_conversions.h"
#include <sensor_msgs/Imu.h>

#include <string>
#include <vector>

#include "quad_grasp_planner/vehicle_params.h"
#include "quad_sim_ode/lockstep_barrier.h"
#include "quad_sim_ode/sim_runner.h"
#include "quad_sim_ode/sim_world.h"

namespace quad_sim_ode {

geometry_msgs::PoseStamped toPoseMsg(const MocapSample& sample, const std::string& frame_id);
sensor_msgs::Imu toImuMsg(const ImuSample& sample, const std::string& frame_id, const ImuParams& params);
nav_msgs::Odometry toOdometryMsg(double stamp, const Eigen::Vector3d& position, const Eigen::Quaterniond& attitude,
                                 const Eigen::Vector3d& velocity_W, const Eigen::Vector3d& omega_B,
                                 const std::string& frame_id, const std::string& child_frame_id);

LockstepReport fromMsg(const quad_grasp_msgs::LockstepAck& msg);

// The simulated vehicle of vehicle.yaml's parameters (the truths only the simulator knows, such as the
// motor lag and drag, keep SimParams' defaults).
SimParams simParamsFrom(const quad_grasp_planner::VehicleParams& vehicle);

// Vehicle parameters from the `vehicle` map (quad_bringup/config/vehicle.yaml, all required; found as
// quad_grasp_planner::loadVehicleParams finds it) and the
// simulator's own parameters from the private namespace (defaults documented in the README).
bool loadSimWorldParams(const quad_grasp_planner::ParamSource& nh, const quad_grasp_planner::ParamSource& pnh, SimWorldParams* params,
                        std::string* why);

// The keys under pnh that neither loader (nor the frame names) reads, each warned about once.
std::vector<std::string> warnUnknownSimKeys(const quad_grasp_planner::ParamSource& pnh);

// The node's stepping parameters from the private namespace (defaults: SimRunnerParams). With
// ~scenario_param set, the initial state comes from that scenario (its first grasp's `initial`), which
// it waits for up to ~scenario_wait [wall s] (split across hosts, the base-station host loads it).
bool loadSimRunnerParams(const quad_grasp_planner::ParamSource& nh, const quad_grasp_planner::ParamSource& pnh, SimRunnerParams* params,
                         std::string* why);

// The radio_link node's parameters from its private namespace (~latency, ~jitter, ~drop_probability,
// ~max_rate, ~seed, ~update_rate; unknown keys are warned about): the link model, the seed of its
// generator (~seed + 7, so that it draws apart from the simulator's sources) and the update rate of
// its real-time timer [Hz]. False, with why, for a wrong type or an out-of-range value.
bool loadRadioLinkParams(const quad_grasp_planner::ParamSource& pnh, RadioLinkParams* params, unsigned* link_seed,
                         double* update_rate, std::string* why);

}  // namespace quad_sim_ode
