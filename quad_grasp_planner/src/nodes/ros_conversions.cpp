#include "quad_grasp_planner/ros_conversions.h"

#include "quad_grasp_planner/geometry.h"

#include <Eigen/Geometry>
#include <vector>

namespace quad_grasp_planner {

FlatBoundary fromMsg(const quad_grasp_msgs::FlatState& msg) {
  FlatBoundary b;
  b.position = toEigen(msg.position);
  b.velocity = toEigen(msg.velocity);
  b.acceleration = toEigen(msg.acceleration);
  b.jerk = toEigen(msg.jerk);
  b.yaw = msg.yaw;
  b.yaw_rate = msg.yaw_rate;
  return b;
}

quad_grasp_msgs::FlatState toFlatStateMsg(const FlatBoundary& b) {
  quad_grasp_msgs::FlatState m;
  m.position = toPointMsg(b.position);
  m.velocity = toVector3Msg(b.velocity);
  m.acceleration = toVector3Msg(b.acceleration);
  m.jerk = toVector3Msg(b.jerk);
  m.yaw = b.yaw;
  m.yaw_rate = b.yaw_rate;
  return m;
}

quad_grasp_msgs::FlatState toFlatStateMsg(const FlatOutput& f) {
  return toFlatStateMsg(FlatBoundary::fromFlatOutput(f));
}

bool fromMsg(const quad_grasp_msgs::ClosureParameters& msg, const std::string& fallback_class,
             ClosureParams* p, std::string* why) {
  std::string cls = msg.closure_class;
  if (cls.empty()) cls = (fallback_class.empty() || fallback_class == "auto") ? "horizontal" : fallback_class;
  if (!parseClosureClass(cls, &p->closure_class)) {
    *why = "unknown guess.closure_class '" + cls + "' (expected horizontal or vertical)";
    return false;
  }
  p->zeta = msg.zeta;
  p->xi = msg.xi;
  p->xi_rate = msg.xi_rate;
  p->duration = msg.duration;
  p->direction = msg.direction < 0 ? -1 : 1;
  return true;
}

quad_grasp_msgs::ClosureParameters toMsg(const ClosureParams& p) {
  quad_grasp_msgs::ClosureParameters m;
  m.closure_class = toString(p.closure_class);
  m.zeta = p.zeta;
  m.xi = p.xi;
  m.xi_rate = p.xi_rate;
  m.duration = p.duration;
  m.direction = static_cast<int8_t>(p.direction);
  return m;
}

std::vector<double> toShapeArray(const TransferShape& shape) {
  if (shape.empty()) return {};
  std::vector<double> a = {shape.continuity == TransferTrajectory::Continuity::kC4 ? 4.0 : 3.0, shape.duration,
                           shape.start_position.x(), shape.start_position.y(), shape.start_position.z(), shape.start_yaw,
                           shape.end_position.x(), shape.end_position.y(), shape.end_position.z(), shape.end_yaw,
                           double(shape.interior.rows()), double(shape.interior_yaw.rows())};
  for (int i = 0; i < shape.interior.rows(); ++i) {
    for (int c = 0; c < 3; ++c) a.push_back(shape.interior(i, c));
  }
  for (int i = 0; i < shape.interior_yaw.rows(); ++i) a.push_back(shape.interior_yaw(i));
  return a;
}

bool fromShapeArray(const std::vector<double>& a, TransferShape* shape, std::string* why) {
  *shape = TransferShape();
  if (a.empty()) return true;
  constexpr size_t kHead = 12;
  const int most = TransferTrajectory::kMaxExtraControlPoints;
  const auto count = [&](size_t i) { return a.size() > i && a[i] >= 0.0 && a[i] <= most && a[i] == std::floor(a[i]); };
  if (a.size() < kHead || (a[0] != 3.0 && a[0] != 4.0) || !count(10) || !count(11) ||
      a.size() != kHead + 3 * size_t(a[10]) + size_t(a[11])) {
    *why = "it is not a depart_shape (3 or 4, T_f, start x y z yaw, end x y z yaw, k <= " + std::to_string(most) +
           ", j <= " + std::to_string(most) + ", 3 k + j values; " + std::to_string(a.size()) + " values given)";
    return false;
  }
  shape->continuity = a[0] == 4.0 ? TransferTrajectory::Continuity::kC4 : TransferTrajectory::Continuity::kC3;
  shape->duration = a[1];
  shape->start_position = Eigen::Vector3d(a[2], a[3], a[4]);
  shape->start_yaw = a[5];
  shape->end_position = Eigen::Vector3d(a[6], a[7], a[8]);
  shape->end_yaw = a[9];
  const int k = int(a[10]), j = int(a[11]);
  shape->interior.resize(k, 3);
  for (int i = 0; i < k; ++i) {
    for (int c = 0; c < 3; ++c) shape->interior(i, c) = a[kHead + 3 * i + c];
  }
  shape->interior_yaw.resize(j);
  for (int i = 0; i < j; ++i) shape->interior_yaw(i) = a[kHead + 3 * k + i];
  const std::string bad = shape->validate();
  if (!bad.empty()) {
    *why = bad;
    return false;
  }
  return true;
}

bool fromMsg(const quad_grasp_msgs::PlanGrasp::Request& msg, PlanRequest* r, std::string* why) {
  r->initial = fromMsg(msg.initial);
  r->final = fromMsg(msg.final);
  r->target_position = toEigen(msg.target_position);
  r->target_velocity = toEigen(msg.target_velocity);
  if (!parseClassChoice(msg.closure_class, &r->closure_class)) {
    *why = "unknown closure_class '" + msg.closure_class + "' (expected auto, horizontal or vertical)";
    return false;
  }
  if (!parsePlanMode(msg.mode, &r->mode)) {
    *why = "unknown mode '" + msg.mode + "' (expected global, local, fixed or transfer)";
    return false;
  }
  if (!parseMeeting(msg.meeting, &r->meeting)) {
    *why = "unknown meeting '" + msg.meeting + "' (expected fixed or free)";
    return false;
  }
  r->grasp_time_guess = msg.grasp_time_guess;
  r->depart_duration_guess = msg.depart_duration_guess;
  r->time_budget = msg.time_budget;
  r->extra_control_points = msg.extra_control_points;
  r->max_evaluations = msg.max_evaluations;
  r->max_tilt = msg.max_tilt;
  r->min_grasp_duration = msg.min_grasp_duration;
  r->sample_period = msg.sample_period;
  r->approach_payload_mass = msg.approach_payload_mass;
  r->depart_payload_mass = msg.depart_payload_mass;
  if (!fromShapeArray(msg.depart_shape_guess, &r->depart_guess, why)) {
    *why = "depart_shape_guess: " + *why;
    return false;
  }
  if (r->mode == PlanMode::kTransfer) return true;  // no closure: the guess is not read
  // A global request may leave the guess empty (all zeros): then it has no guess to refine.
  const bool empty_guess = msg.guess.closure_class.empty() && msg.guess.duration == 0.0 &&
                           msg.guess.zeta == 0.0 && msg.guess.xi == 0.0 && msg.guess.xi_rate == 0.0;
  if (empty_guess && r->mode == PlanMode::kGlobal) {
    r->guess.duration = 0.0;
    return true;
  }
  return fromMsg(msg.guess, msg.closure_class, &r->guess, why);
}

void toMsg(const PlanResult& plan, quad_grasp_msgs::PlanGrasp::Response* res) {
  res->success = plan.success;
  res->message = plan.message;
  res->planning_time = plan.planning_time;
  if (!plan.success) return;
  quad_grasp_msgs::GraspTrajectory& t = res->trajectory;
  t.header.frame_id = "world";
  t.header.stamp = ros::Time(0);
  t.sample_period = plan.sample_period;
  t.grasp_time = plan.graspTime();
  t.grasp_duration = plan.grasp_duration;
  t.duration = plan.totalDuration();
  t.points.reserve(plan.samples.size());
  for (const TrajectorySample& s : plan.samples) t.points.push_back(toMsg(s));
  res->closure = toMsg(plan.closure);
  res->grasp_start = toFlatStateMsg(plan.grasp_start);
  res->grasp_end = toFlatStateMsg(plan.grasp_end);
  // The heading in (-pi, pi], whatever turn the plan took to get there (the trajectory's points keep
  // the unwrapped yaw it flies).
  res->grasp_start.yaw = wrapToPi(res->grasp_start.yaw);
  res->grasp_end.yaw = wrapToPi(res->grasp_end.yaw);
  res->depart_shape = toShapeArray(plan.depart.freeShape());
}

PlanResult answerPlanGrasp(const GraspPlanner& planner, const quad_grasp_msgs::PlanGrasp::Request& req,
                           quad_grasp_msgs::PlanGrasp::Response* res) {
  PlanRequest request;
  std::string parse_error;
  PlanResult plan;
  if (!fromMsg(req, &request, &parse_error)) {
    plan.message = parse_error;
  } else {
    plan = planner.plan(request);
  }
  *res = quad_grasp_msgs::PlanGrasp::Response();
  toMsg(plan, res);
  return plan;
}

bool loadPlannerOptions(const ParamSource& pnh, const VehicleParams& vehicle, PlannerOptions* out, std::string* why) {
  PlannerOptions options = *out;
  // Leave part of every rotor's range to the controller: a time-optimal plan rides the limits, and a
  // plan that uses all of them leaves nothing to correct tracking errors with.
  double margin = 0.0;
  warnUnknownKeys(pnh, {"time_budget", "max_transfer_duration", "max_grasp_duration", "rotor_force_margin",
                        "transfer_extra_points", "transfer_extra_yaw_points", "transfer_continuity", "shape_approach", "shape_margin", "shape_rate_margin", "shape_motor_lag", "shape_continuation", "shape_time_budget", "shape_refine_samples", "shape_solver", "max_tilt",
                        "plan_max_tilt", "shape_samples_per_span", "shape_coarsest_points", "shape_stop_gain", "search_c3_transfers",
                        "min_height", "island_extra_points", "search_threads"},
                  "plan_grasp_server");
  constexpr long kMaxPoints = TransferTrajectory::kMaxExtraControlPoints;
  long extra_points = 0, extra_yaw_points = 0, island_points = options.island_extra_points, continuity = 3,
       search_threads = options.search_threads, samples_per_span = options.shape.samples_per_span,
       coarsest_points = options.shape.coarsest_points;
  options.min_height = 0.05;  // the lab has a floor
  double plan_max_tilt = 1.2;  // [rad] along the whole plan, the controller's max_tilt; 0: none (README, Optimality)
  if (!readNumbers(pnh,
                   {{"time_budget", &options.time_budget},
                    {"max_transfer_duration", &options.transfer.max_duration},
                    {"max_grasp_duration", &options.max_grasp_duration},
                    {"rotor_force_margin", &margin},
                    {"max_tilt", &options.shape.max_tilt},
                    {"plan_max_tilt", &plan_max_tilt},
                    {"shape_margin", &options.shape.margin},
                    {"shape_rate_margin", &options.shape.rate_margin},
                    {"shape_motor_lag", &options.shape.motor_lag},
                    {"shape_continuation", &options.shape.continuation},
                    {"shape_time_budget", &options.shape.time_budget},
                    {"shape_stop_gain", &options.shape.stop_gain},
                    {"min_height", &options.min_height}},
                   why) ||
      !readIntegers(pnh,
                    {{"transfer_extra_points", &extra_points, 0, kMaxPoints},
                     {"transfer_extra_yaw_points", &extra_yaw_points, 0, kMaxPoints},
                     {"island_extra_points", &island_points, 0, kMaxPoints},
                     {"transfer_continuity", &continuity, 3, 4},
                     {"search_threads", &search_threads, 0, 64},
                     {"shape_samples_per_span", &samples_per_span, 2, 32},
                     {"shape_coarsest_points", &coarsest_points, 1, kMaxPoints}},
                    why)) {
    return false;
  }
  options.shape.extra_control_points = static_cast<int>(extra_points);
  options.shape.extra_yaw_points = static_cast<int>(extra_yaw_points);
  options.island_extra_points = static_cast<int>(island_points);
  options.search_threads = static_cast<int>(search_threads);
  options.shape.samples_per_span = static_cast<int>(samples_per_span);
  options.shape.coarsest_points = static_cast<int>(coarsest_points);
  options.shape.continuity = continuity == 4 ? TransferTrajectory::Continuity::kC4 : TransferTrajectory::Continuity::kC3;
  if (!(options.shape.margin >= 0.0)) {
    *why = pnh.resolveName("shape_margin") + " must be >= 0";
    return false;
  }
  if (!(options.shape.rate_margin >= 0.0)) {
    *why = pnh.resolveName("shape_rate_margin") + " must be >= 0";
    return false;
  }
  if (!(options.shape.motor_lag >= 0.0 && options.shape.motor_lag <= 0.2)) {
    *why = pnh.resolveName("shape_motor_lag") + " must be in [0, 0.2] s";
    return false;
  }
  if (!(options.shape.continuation > 0.0 && options.shape.continuation < 1.0)) {
    *why = pnh.resolveName("shape_continuation") + " must be in (0, 1)";
    return false;
  }
  if (!(options.shape.time_budget > 0.0)) {
    *why = pnh.resolveName("shape_time_budget") + " must be > 0";
    return false;
  }
  if (!(options.shape.stop_gain >= 0.0 && options.shape.stop_gain < 0.1)) {
    *why = pnh.resolveName("shape_stop_gain") + " must be in [0, 0.1) (a share of T)";
    return false;
  }
  if (pnh.hasParam("shape_approach") && !pnh.getParam("shape_approach", options.shape_approach)) {
    *why = pnh.resolveName("shape_approach") + " must be a bool";
    return false;
  }
  if (pnh.hasParam("shape_refine_samples") && !pnh.getParam("shape_refine_samples", options.shape.refine_samples)) {
    *why = pnh.resolveName("shape_refine_samples") + " must be a bool";
    return false;
  }
  if (pnh.hasParam("search_c3_transfers") && !pnh.getParam("search_c3_transfers", options.search_c3_transfers)) {
    *why = pnh.resolveName("search_c3_transfers") + " must be a bool";
    return false;
  }
  if (pnh.hasParam("shape_solver")) {
    std::string solver;
    if (!pnh.getParam("shape_solver", solver) || (solver != "slsqp" && solver != "sqp")) {
      *why = pnh.resolveName("shape_solver") + " must be \"slsqp\" (NLopt's) or \"sqp\" (the planner's own)";
      return false;
    }
    options.shape.solver = solver == "sqp" ? ShapeSolver::kSqp : ShapeSolver::kSlsqp;
  }
  if (!(options.shape.max_tilt > 0.0)) {
    *why = pnh.resolveName("max_tilt") + " must be > 0";
    return false;
  }
  if (!(plan_max_tilt >= 0.0 && plan_max_tilt <= M_PI)) {
    *why = pnh.resolveName("plan_max_tilt") + " must be in [0, pi] rad (0: none)";
    return false;
  }
  options.max_tilt = plan_max_tilt > 0.0 ? plan_max_tilt : kNoTiltLimit;
  if (!(options.time_budget > 0.0) || !(options.transfer.max_duration > options.transfer.min_duration) ||
      !(options.max_grasp_duration > 0.0)) {
    *why = "~time_budget, ~max_transfer_duration and ~max_grasp_duration must be > 0";
    return false;
  }
  VehicleParams planning_vehicle = vehicle;
  planning_vehicle.min_rotor_force += margin;
  planning_vehicle.max_rotor_force -= margin;
  if (margin < 0.0 || !planning_vehicle.isValid()) {
    *why = pnh.resolveName("rotor_force_margin") + " = " + std::to_string(margin) +
           " N leaves no usable rotor range: " + planning_vehicle.validate();
    return false;
  }
  options.rotor_force_margin = margin;  // relaxed per request where its own boundaries need the band
  *out = options;
  return true;
}

}  // namespace quad_grasp_planner
