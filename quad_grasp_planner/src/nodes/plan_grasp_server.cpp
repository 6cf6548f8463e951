// plan_grasp_server: offers the plan_grasp service (quad_grasp_msgs/PlanGrasp, DESIGN.md section 3).
// Parameters: vehicle/* (required, quad_bringup/config/vehicle.yaml), ~time_budget [s],
// ~max_transfer_duration [s], ~max_grasp_duration [s], ~rotor_force_margin [N] (planned forces stay
// this far inside [F_min, F_max], leaving the rest to the controller; default 0),
// ~transfer_extra_points (0: the thesis' transfers; k: k extra control points placed by the optimiser,
// PlannerOptions::shape), ~max_tilt [rad] (1.2, kept by those shaped transfers) and ~min_height [m]
// (0.05: a plan taking the body or gripper lower, the floor being z = 0, is refused), ~island_extra_points
// (4: a departure island, PlannerOptions::island_extra_points, is reshaped with that many; 0: never),
// ~transfer_extra_yaw_points (0: with ~transfer_extra_points > 0, that many extra yaw control points too).
#include <ros/ros.h>

#include "quad_grasp_planner/grasp_planner.h"
#include "quad_grasp_planner/ros_conversions.h"

namespace qgp = quad_grasp_planner;

int main(int argc, char** argv) {
  ros::init(argc, argv, "plan_grasp_server");
  ros::NodeHandle nh, pnh("~");
  qgp::VehicleParams vehicle;
  std::string why;
  if (!qgp::loadVehicleParams(nh, &vehicle, &why)) {
    ROS_FATAL("plan_grasp_server: %s", why.c_str());
    return 1;
  }
  qgp::PlannerOptions options;
  // Leave part of every rotor's range to the controller: a time-optimal plan rides the limits, and a
  // plan that uses all of them leaves nothing to correct tracking errors with.
  double margin = 0.0;
  qgp::warnUnknownKeys(pnh, {"time_budget", "max_transfer_duration", "max_grasp_duration", "rotor_force_margin",
                             "transfer_extra_points", "transfer_extra_yaw_points", "max_tilt", "min_height",
                             "island_extra_points"},
                       "plan_grasp_server");
  constexpr long kMaxPoints = qgp::TransferTrajectory::kMaxExtraControlPoints;
  long extra_points = 0, extra_yaw_points = 0, island_points = options.island_extra_points;
  options.min_height = 0.05;  // the lab has a floor
  if (!qgp::readNumbers(pnh,
                        {{"time_budget", &options.time_budget},
                         {"max_transfer_duration", &options.transfer.max_duration},
                         {"max_grasp_duration", &options.max_grasp_duration},
                         {"rotor_force_margin", &margin},
                         {"max_tilt", &options.shape.max_tilt},
                         {"min_height", &options.min_height}},
                        &why) ||
      !qgp::readIntegers(pnh,
                         {{"transfer_extra_points", &extra_points, 0, kMaxPoints},
                          {"transfer_extra_yaw_points", &extra_yaw_points, 0, kMaxPoints},
                          {"island_extra_points", &island_points, 0, kMaxPoints}},
                         &why)) {
    ROS_FATAL("plan_grasp_server: %s", why.c_str());
    return 1;
  }
  options.shape.extra_control_points = static_cast<int>(extra_points);
  options.shape.extra_yaw_points = static_cast<int>(extra_yaw_points);
  options.island_extra_points = static_cast<int>(island_points);
  if (!(options.shape.max_tilt > 0.0)) {
    ROS_FATAL("plan_grasp_server: ~max_tilt must be > 0");
    return 1;
  }
  if (!(options.time_budget > 0.0) || !(options.transfer.max_duration > options.transfer.min_duration) ||
      !(options.max_grasp_duration > 0.0)) {
    ROS_FATAL("plan_grasp_server: ~time_budget, ~max_transfer_duration and ~max_grasp_duration must be > 0");
    return 1;
  }
  qgp::VehicleParams planning_vehicle = vehicle;
  planning_vehicle.min_rotor_force += margin;
  planning_vehicle.max_rotor_force -= margin;
  if (margin < 0.0 || !planning_vehicle.isValid()) {
    ROS_FATAL("plan_grasp_server: ~rotor_force_margin = %.3f N leaves no usable rotor range: %s", margin,
              planning_vehicle.validate().c_str());
    return 1;
  }
  options.rotor_force_margin = margin;  // relaxed per request where its own boundaries need the band
  const qgp::GraspPlanner planner(vehicle, options);

  ros::ServiceServer server = nh.advertiseService<quad_grasp_msgs::PlanGrasp::Request,
                                                  quad_grasp_msgs::PlanGrasp::Response>(
      "plan_grasp", [&](quad_grasp_msgs::PlanGrasp::Request& req, quad_grasp_msgs::PlanGrasp::Response& res) {
        qgp::PlanRequest request;
        std::string parse_error;
        qgp::PlanResult plan;
        if (!qgp::fromMsg(req, &request, &parse_error)) {
          plan.message = parse_error;
        } else {
          plan = planner.plan(request);
        }
        qgp::toMsg(plan, &res);
        const std::string mode = req.mode.empty() ? "global" : req.mode;
        const std::string cls = req.closure_class.empty() ? "auto" : req.closure_class;
        if (plan.success) {
          ROS_INFO("plan_grasp: mode=%s class=%s -> %s closure, total %.3f s (t_g %.3f s), planning %.1f ms",
                   mode.c_str(), cls.c_str(), qgp::toString(plan.closure.closure_class), plan.totalDuration(),
                   plan.graspTime(), 1e3 * plan.planning_time);
        } else {
          ROS_WARN("plan_grasp: mode=%s class=%s -> failed after %.1f ms: %s", mode.c_str(), cls.c_str(),
                   1e3 * plan.planning_time, plan.message.c_str());
        }
        return true;  // failures are answered with success=false, never by dropping the call
      });
  ROS_INFO("plan_grasp_server: offering %s (budget %.2f s, vehicle m = %.4f kg, planning F in [%.2f, %.2f] N, "
           "%d extra transfer control points)",
           server.getService().c_str(), options.time_budget, vehicle.mass, planning_vehicle.min_rotor_force,
           planning_vehicle.max_rotor_force, options.shape.extra_control_points);
  ros::spin();
  return 0;
}
