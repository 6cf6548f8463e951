// plan_grasp CLI: plans a scenario file (DESIGN.md section 3) without a ROS master.
//   rosrun quad_grasp_planner plan_grasp <scenario.yaml|name> [--out traj.csv|traj.json]
//          [--vehicle vehicle.yaml] [--budget seconds] [--margin newtons] [--payload kg] [--extra K] [--extra-yaw J]
//          [--c4] [--max-tilt RAD]  (a tilt limit the whole plan keeps, as plan_grasp_server's ~plan_max_tilt; default none)
//          [--meeting fixed|free]  (overrides the scenario's target.meeting)
//          [--departure-only] [--rate-margin K]  (with --extra: as the launch files fly, --extra 4 --extra-yaw 4
//          --margin 1 --departure-only --rate-margin 0.15 --refine-samples --sqp)
//          [--continuation R] [--shape-budget S] [--refine-samples]  (ShapeOptions::continuation, the wall
//          budget of each transfer's shaping [s], default 1, and ShapeOptions::refine_samples: e.g.
//          --extra 24 --extra-yaw 12 --continuation 0.67 --shape-budget 10 --refine-samples, doc/optimality.md, "Many points")
//          [--sqp]  (ShapeOptions::solver kSqp: the planner's own SQP places the points, doc/optimality.md, "Our own SQP")
// A bare name is looked up as <name>.yaml in the directories of $QUAD_GRASP_SCENARIO_PATH (colon-
// separated), and the vehicle file defaults to $QUAD_GRASP_VEHICLE_FILE: quad_bringup exports both (its
// scenarios/ and config/vehicle.yaml) through a catkin environment hook, so this package reads no file
// of a package it does not depend on. Exit status 0 only when every grasp of the scenario was planned.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

#include "quad_grasp_planner/grasp_planner.h"
#include "quad_grasp_planner/scenario_io.h"

namespace qgp = quad_grasp_planner;

namespace {

int usage() {
  std::fprintf(stderr,
               "usage: plan_grasp <scenario.yaml|name> [--out traj.csv|traj.json] [--vehicle vehicle.yaml] "
               "[--budget seconds] [--margin newtons] [--payload kg] [--extra K] [--extra-yaw J] [--c4] [--max-tilt RAD] [--meeting fixed|free] [--departure-only] [--rate-margin K] [--continuation R] [--shape-budget S] [--refine-samples] [--sqp]\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string scenario, out, vehicle_path, meeting;
  const qgp::ShapeOptions shape_defaults;
  double budget = 1.0, margin = 0.0, payload = 0.0, max_tilt = 0.0, rate_margin = 0.0,
         continuation = shape_defaults.continuation, shape_budget = shape_defaults.time_budget;
  int extra = 0, extra_yaw = 0;
  bool c4 = false, departure_only = false, refine_samples = false, sqp = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--c4")) {
      c4 = true;
    } else if (!std::strcmp(argv[i], "--departure-only")) {
      departure_only = true;
    } else if (!std::strcmp(argv[i], "--refine-samples")) {
      refine_samples = true;
    } else if (!std::strcmp(argv[i], "--sqp")) {
      sqp = true;
    } else if (!std::strcmp(argv[i], "--rate-margin") && i + 1 < argc) {
      rate_margin = std::atof(argv[++i]);
    } else if (!std::strcmp(argv[i], "--continuation") && i + 1 < argc) {
      continuation = std::atof(argv[++i]);
    } else if (!std::strcmp(argv[i], "--shape-budget") && i + 1 < argc) {
      shape_budget = std::atof(argv[++i]);
    } else if (!std::strcmp(argv[i], "--out") && i + 1 < argc) {
      out = argv[++i];
    } else if (!std::strcmp(argv[i], "--vehicle") && i + 1 < argc) {
      vehicle_path = argv[++i];
    } else if (!std::strcmp(argv[i], "--extra") && i + 1 < argc) {
      extra = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--extra-yaw") && i + 1 < argc) {
      extra_yaw = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--meeting") && i + 1 < argc) {
      meeting = argv[++i];
    } else if (!std::strcmp(argv[i], "--budget") && i + 1 < argc) {
      budget = std::atof(argv[++i]);
    } else if (!std::strcmp(argv[i], "--max-tilt") && i + 1 < argc) {
      max_tilt = std::atof(argv[++i]);
    } else if (!std::strcmp(argv[i], "--margin") && i + 1 < argc) {
      margin = std::atof(argv[++i]);
    } else if (!std::strcmp(argv[i], "--payload") && i + 1 < argc) {
      payload = std::atof(argv[++i]);
    } else if (argv[i][0] == '-' || !scenario.empty()) {
      return usage();
    } else {
      scenario = argv[i];
    }
  }
  qgp::Meeting meeting_choice = qgp::Meeting::kFixed;
  if (scenario.empty() || !(budget > 0.0) || extra < 0 || extra > qgp::TransferTrajectory::kMaxExtraControlPoints ||
      extra_yaw < 0 || extra_yaw > qgp::TransferTrajectory::kMaxExtraControlPoints ||
      !(max_tilt >= 0.0 && max_tilt <= M_PI) || !(rate_margin >= 0.0) || !(continuation > 0.0 && continuation < 1.0) || !(shape_budget > 0.0) ||
      !qgp::parseMeeting(meeting, &meeting_choice)) {
    return usage();
  }
  std::string why;
  if (!qgp::resolveScenarioFile(scenario, &scenario, &why) ||
      (vehicle_path.empty() && !qgp::defaultVehicleFile(&vehicle_path, &why))) {
    std::fprintf(stderr, "plan_grasp: %s\n", why.c_str());
    return 1;
  }
  qgp::VehicleParams vehicle;
  if (!qgp::loadVehicleYaml(vehicle_path, &vehicle, &why)) {
    std::fprintf(stderr, "plan_grasp: vehicle: %s\n", why.c_str());
    return 1;
  }
  std::vector<qgp::ScenarioGrasp> grasps;
  if (!qgp::loadScenarioYaml(scenario, &grasps, &why)) {
    std::fprintf(stderr, "plan_grasp: scenario: %s\n", why.c_str());
    return 1;
  }
  // As plan_grasp_server's ~rotor_force_margin: planned forces stay this far inside the limits.
  qgp::VehicleParams shrunk = vehicle;
  shrunk.min_rotor_force += margin;
  shrunk.max_rotor_force -= margin;
  if (margin < 0.0 || !shrunk.isValid()) {
    std::fprintf(stderr, "plan_grasp: --margin %.3f N leaves no usable rotor range: %s\n", margin,
                 shrunk.validate().c_str());
    return 1;
  }
  qgp::PlannerOptions options;
  options.rotor_force_margin = margin;
  options.time_budget = budget;
  options.shape.extra_control_points = extra;
  options.shape.extra_yaw_points = extra_yaw;
  if (c4) options.shape.continuity = qgp::TransferTrajectory::Continuity::kC4;
  options.shape_approach = !departure_only;
  options.shape.rate_margin = rate_margin;
  options.shape.continuation = continuation;
  options.shape.time_budget = shape_budget;
  options.shape.refine_samples = refine_samples;
  if (sqp) options.shape.solver = quad_grasp_planner::ShapeSolver::kSqp;
  if (max_tilt > 0.0) options.max_tilt = max_tilt;
  const qgp::GraspPlanner planner(vehicle, options);
  qgp::FlatBoundary previous_end;
  for (size_t i = 0; i < grasps.size(); ++i) {
    qgp::setPayload(payload, &grasps[i]);
    qgp::PlanRequest req = grasps[i].request;
    if (grasps[i].chained) req.initial = previous_end;
    if (!meeting.empty()) req.meeting = meeting_choice;
    const qgp::PlanResult plan = planner.plan(req);
    if (!plan.success) {
      std::printf("grasp %zu: FAILED after %.1f ms: %s\n", i + 1, 1e3 * plan.planning_time, plan.message.c_str());
      return 1;
    }
    std::printf("grasp %zu: %s closure (zeta %.3f, xi %.3f, xi_dot %.3f, direction %+d), %s meeting at "
                "(%.3f, %.3f, %.3f), t_g = %.3f s, T_g = %.3f s, total %.3f s, planning %.1f ms, max rotor-limit "
                "violation %.2e N, max tilt %.2f rad\n",
                i + 1, qgp::toString(plan.closure.closure_class), plan.closure.zeta, plan.closure.xi,
                plan.closure.xi_rate, plan.closure.direction, qgp::toString(plan.meeting), plan.meeting_point.x(),
                plan.meeting_point.y(), plan.meeting_point.z(), plan.graspTime(), plan.grasp_duration,
                plan.totalDuration(), 1e3 * plan.planning_time, plan.max_violation, plan.max_tilt);
    if (!out.empty()) {
      std::string path = out;
      if (grasps.size() > 1) {
        const size_t dot = out.rfind('.');
        path = out.substr(0, dot) + "_" + std::to_string(i + 1) + out.substr(dot);
      }
      if (!qgp::writeTrajectory(path, plan, &why)) {
        std::fprintf(stderr, "plan_grasp: %s\n", why.c_str());
        return 1;
      }
      std::printf("  wrote %zu points to %s\n", plan.samples.size(), path.c_str());
    }
    previous_end = qgp::planEndState(plan);
  }
  return 0;
}
