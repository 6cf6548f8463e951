// plan_grasp_server: offers the plan_grasp service (quad_grasp_msgs/PlanGrasp, DESIGN.md section 3).
// Parameters: vehicle/* (required, quad_bringup/config/vehicle.yaml), ~time_budget [s],
// ~max_transfer_duration [s], ~max_grasp_duration [s], ~rotor_force_margin [N] (planned forces stay
// this far inside [F_min, F_max], leaving the rest to the controller; default 0),
// ~transfer_extra_points (0: the thesis' transfers; k: k extra control points placed by the optimiser,
// PlannerOptions::shape), ~max_tilt [rad] (1.2, kept by those shaped transfers) and ~min_height [m]
// (0.05: a plan taking the body or gripper lower, the floor being z = 0, is refused), ~island_extra_points
// (4: a departure island, PlannerOptions::island_extra_points, is reshaped with that many; 0: never),
// ~transfer_extra_yaw_points (0: with ~transfer_extra_points > 0, that many extra yaw control points too),
// ~transfer_continuity (3: the thesis' C^3 transfers; 4: C^4 ones, no steps of the planned forces),
// ~shape_approach (true; false: with extra points only the departure is reshaped), ~shape_margin [N] (0),
// ~shape_rate_margin [N s^2/rad^2] (0: none; more room per (rad/s)^2 of roll and pitch rate),
// ~shape_motor_lag [s] (0: the rotor limits bound the planned forces; tau: the command that makes them
// through a first-order rotor lag tau, F + tau dF/dt; README, "Optimality"),
// ~plan_max_tilt [rad] (1.2: the controller's max_tilt, kept along the whole plan; 0: none),
// ~shape_continuation (0.5: each continuation level of the shaping has half the points of the next),
// ~shape_time_budget [s] (1: wall budget of each transfer's shaping), ~shape_refine_samples (false: a
// shaped answer that breaks the limits between its samples has every constraint backed off; true: those
// instants become samples), ~shape_solver ("slsqp": NLopt's SLSQP places the points; "sqp": the planner's
// own SQP, several times faster with many points: doc/optimality.md, "Our own SQP"), ~search_threads
// (0: the global search's tasks on as many threads as the machine has cores; 1: one after the other; the
// plan is the same either way), ~shape_samples_per_span (6: constraint samples per knot span),
// ~shape_coarsest_points (1: the continuation goes down to the fewest points; n: no level below n),
// ~shape_stop_gain (3e-5: the SQP stops where its step predicts less than this share of T to gain),
// ~search_c3_transfers (false; true with ~transfer_continuity 4: the closure searches plan the thesis' C^3
// transfers and the shaping makes them C^4; README, "Optimality").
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
  if (!qgp::loadPlannerOptions(pnh, vehicle, &options, &why)) {
    ROS_FATAL("plan_grasp_server: %s", why.c_str());
    return 1;
  }
  const qgp::GraspPlanner planner(vehicle, options);

  ros::ServiceServer server = nh.advertiseService<quad_grasp_msgs::PlanGrasp::Request,
                                                  quad_grasp_msgs::PlanGrasp::Response>(
      "plan_grasp", [&](quad_grasp_msgs::PlanGrasp::Request& req, quad_grasp_msgs::PlanGrasp::Response& res) {
        const qgp::PlanResult plan = qgp::answerPlanGrasp(planner, req, &res);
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
           "%d extra transfer control points, C^%d transfers)",
           server.getService().c_str(), options.time_budget, vehicle.mass,
           vehicle.min_rotor_force + options.rotor_force_margin, vehicle.max_rotor_force - options.rotor_force_margin,
           options.shape.extra_control_points, static_cast<int>(options.shape.continuity));
  ros::spin();
  return 0;
}
