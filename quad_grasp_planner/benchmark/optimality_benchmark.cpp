// Optimality benchmark: how far our transfers are from the vehicle's true minimum time.
//   rosrun quad_grasp_planner optimality_benchmark [--random N] [--intervals N] [--all-guesses]
//          [--no-lag] [--max-tilt RAD] [--margin N] [--reference-margin N] [--reference-rate-margin K]
//          [--extra K] [--extra-yaw J]
//          [--compare K:J[:c4][:refine][:sqp][:cont=R][:budget=S][:rate=R][:lag=S][:departure][:sps=N][:coarsest=N][:c3search][:gain=G],...]
//          [--verbose]
// --shape-budget S and --shape-iterations K set the extended spaces' ShapeOptions::time_budget [s] and
// max_iterations (how far SLSQP gets when given more), --continuation R their ShapeOptions::continuation.
// --reference-margin N solves the reference with the rotor limits shrunk by N at both ends (the planner's
// margin is --margin): the vehicle's minimum under the margin a plan keeps, which splits our ratio into
// what the margin costs and what the search space does. --reference-rate-margin K also keeps K x (w_x^2 +
// w_y^2) of roll and pitch rate inside those limits (OcpOptions::rate_margin): the minimum under the
// constraints a plan shaped with ShapeOptions::rate_margin K (:rate=K) keeps.
// --extra K (and --extra-yaw J) also plans every scenario with K extra transfer control points of the
// position (J of the yaw; PlannerOptions::shape) and reports both search spaces side by side against the
// same reference, per transfer; --compare K:J,... adds more such configurations to the same run, each
// summarised in one line (median ratio, median total, planning time); K:J:c4 plans that configuration
// with C^4 transfers (TransferTrajectory::Continuity::kC4; there K may be 0), :refine with
// ShapeOptions::refine_samples, :sqp with the planner's own SQP (ShapeOptions::solver kSqp; --sqp for
// --extra), :cont=R with ShapeOptions::continuation R, :budget=S with a shaping
// budget of S seconds per transfer, :rate=R with ShapeOptions::rate_margin R, :departure with only the
// departure shaped (:rate=0.15 is what the launch files fly, with 10:5:refine:sqp). --departure-only and
// --rate-margin K plan the extended spaces as the launch files fly them (only the departure shaped,
// ShapeOptions::rate_margin).
// Plans the benchmark's scenarios (global mode, the planner's default options and the launch files'
// 1 N rotor-force margin), then, for each transfer of each plan, solves the minimum-time problem of the
// full rigid-body model between the same two boundary states (position, velocity, attitude, body rates)
// with the vehicle's true rotor limits and a tilt limit, by direct multiple shooting with IPOPT
// (min_time_ocp.h), started from our transfer. The end attitude is reached with our transfer's yaw
// winding ("as planned") and with the other one (q -> -q: the yaw's total turn 2 pi longer or shorter);
// "free" is the better. With the motor lag (the simulator's 20 ms), the rotor forces are states,
// continuous, and start and end at our plan's. Every solution is re-integrated with a 0.1 ms step and
// counts only when it lands within 1 cm and 0.02 rad of the end state.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "benchmark_scenarios.h"
#include "min_time_ocp.h"
#include "quad_grasp_planner/flat_map.h"
#include "quad_grasp_planner/grasp_planner.h"
#include "quad_grasp_planner/shape_optimisation.h"

using namespace quad_grasp_planner;
using optimality::BodyState;
using optimality::OcpGuess;
using optimality::OcpOptions;
using optimality::OcpSolution;

namespace {

constexpr double kMotorTimeConstant = 0.02;   // [s], sim.yaml

double maxTilt(const VehicleParams& vehicle, const TransferTrajectory& transfer) {
  double tilt = 0.0;
  for (double t = 0.0; t <= transfer.duration(); t += 1e-3) {
    tilt = std::max(tilt, optimality::tiltOf(optimality::stateOf(vehicle, transfer, t).attitude));
  }
  return tilt;
}

struct Leg {
  std::string name;
  double ours = 0.0, ours_tilt = 0.0;
  double shaped = NAN, shaped_tilt = NAN;  // with --extra: the extended search space's transfer
  std::vector<double> compared;            // with --compare: each configuration's transfer (NaN: failed)
  OcpSolution planned, other, lagged;
  double free() const {
    const bool a = planned.verified(), b = other.verified();
    if (a && b) return std::min(planned.duration, other.duration);
    return a ? planned.duration : b ? other.duration : NAN;
  }
};

double median(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string format2(double x) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.2f", x);
  return buffer;
}

const char* mark(const OcpSolution& s) { return s.verified() ? "" : s.converged ? " (unverified)" : " (not converged)"; }

}  // namespace

namespace {

// One configuration of --compare: "K:J" and optional suffixes ":c4" (C^4 transfers), ":refine"
// (ShapeOptions::refine_samples), ":cont=R" (ShapeOptions::continuation), ":budget=S" (its time_budget [s]),
// ":sqp" (ShapeOptions::solver kSqp), ":rate=R" (ShapeOptions::rate_margin), ":lag=S" (ShapeOptions::motor_lag
// [s]), ":departure" (only the
// departure shaped: PlannerOptions::shape_approach false), ":sps=N" (ShapeOptions::samples_per_span),
// ":coarsest=N" (ShapeOptions::coarsest_points), ":c3search" (PlannerOptions::search_c3_transfers),
// ":gain=G" (ShapeOptions::stop_gain).
struct Compared {
  int k = 0, j = 0;
  bool c4 = false, refine = false, sqp = false, departure = false, c3search = false;
  double continuation = 0.0, budget = 0.0;  // 0: the run's
  double rate_margin = -1.0;                  // < 0: the run's
  double motor_lag = -1.0;                    // < 0: the run's
  int samples_per_span = 0;                   // 0: the run's
  int coarsest = 0;                           // 0: the run's
  double stop_gain = -1.0;                    // < 0: the run's
  std::string label;                          // the suffixes, for the summary line
};

bool parseCompared(const std::string& text, Compared* c) {
  int used = 0;
  if (std::sscanf(text.c_str(), "%d:%d%n", &c->k, &c->j, &used) != 2) return false;
  for (size_t at = used; at < text.size();) {
    if (text[at] != ':') return false;
    const size_t end = std::min(text.find(':', at + 1), text.size());
    const std::string suffix = text.substr(at + 1, end - at - 1);
    char* rest = nullptr;
    if (suffix == "c4") {
      c->c4 = true;
    } else if (suffix == "refine") {
      c->refine = true;
    } else if (suffix == "sqp") {
      c->sqp = true;
    } else if (suffix == "departure") {
      c->departure = true;
    } else if (suffix == "c3search") {
      c->c3search = true;
    } else if (!suffix.compare(0, 5, "gain=")) {
      c->stop_gain = std::strtod(suffix.c_str() + 5, &rest);
      if (*rest != '\0' || !(c->stop_gain >= 0.0)) return false;
    } else if (!suffix.compare(0, 9, "coarsest=")) {
      c->coarsest = static_cast<int>(std::strtol(suffix.c_str() + 9, &rest, 10));
      if (*rest != '\0' || c->coarsest < 1) return false;
    } else if (!suffix.compare(0, 5, "rate=")) {
      c->rate_margin = std::strtod(suffix.c_str() + 5, &rest);
      if (*rest != '\0' || !(c->rate_margin >= 0.0)) return false;
    } else if (!suffix.compare(0, 4, "lag=")) {
      c->motor_lag = std::strtod(suffix.c_str() + 4, &rest);
      if (*rest != '\0' || !(c->motor_lag >= 0.0)) return false;
    } else if (!suffix.compare(0, 5, "cont=")) {
      c->continuation = std::strtod(suffix.c_str() + 5, &rest);
      if (*rest != '\0' || !(c->continuation > 0.0 && c->continuation < 1.0)) return false;
    } else if (!suffix.compare(0, 4, "sps=")) {
      c->samples_per_span = static_cast<int>(std::strtol(suffix.c_str() + 4, &rest, 10));
      if (*rest != '\0' || c->samples_per_span < 2) return false;
    } else if (!suffix.compare(0, 7, "budget=")) {
      c->budget = std::strtod(suffix.c_str() + 7, &rest);
      if (*rest != '\0' || !(c->budget > 0.0)) return false;
    } else {
      return false;
    }
    c->label += ", " + suffix;
    at = end;
  }
  return c->k >= (c->c4 ? 0 : 1) && c->j >= 0;
}

}  // namespace

int main(int argc, char** argv) {
  int random_count = 6, first = 1 << 30, extra = 0, extra_yaw = 0;
  std::vector<Compared> compare;  // --compare K:J[:c4],...: more configurations in the same run
  double margin = 1.0;  // [N], as base_station.launch's rotor_force_margin
  double reference_margin = 0.0;  // [N] the reference's limits: the vehicle's, shrunk by this at both ends
  double shape_budget = 0.0;      // > 0: ShapeOptions::time_budget [s] of the extended spaces
  int shape_iterations = 0;       // > 0: ShapeOptions::max_iterations
  double screen = -1.0;           // >= 0: ShapeOptions::screen_rows [N]
  bool departure_only = false;    // PlannerOptions::shape_approach false (the launch files')
  double rate_margin = 0.0;       // ShapeOptions::rate_margin [N s^2/rad^2] (the launch files: 0.15)
  double motor_lag = 0.0;         // ShapeOptions::motor_lag [s]
  double continuation = ShapeOptions().continuation;  // ShapeOptions::continuation
  bool refine_samples = false;  // ShapeOptions::refine_samples
  bool sqp = false;             // ShapeOptions::solver kSqp
  bool all_guesses = false, lag = true, verbose = false;
  OcpOptions options;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--random") && i + 1 < argc) random_count = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--intervals") && i + 1 < argc) options.intervals = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--max-tilt") && i + 1 < argc) options.max_tilt = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--all-guesses")) all_guesses = true;
    else if (!std::strcmp(argv[i], "--no-lag")) lag = false;
    else if (!std::strcmp(argv[i], "--verbose")) verbose = true;
    else if (!std::strcmp(argv[i], "--exact-hessian")) options.exact_hessian = true;
    else if (!std::strcmp(argv[i], "--extra") && i + 1 < argc) extra = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--extra-yaw") && i + 1 < argc) extra_yaw = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--compare") && i + 1 < argc) {
      std::string list = argv[++i];
      for (size_t from = 0; from <= list.size();) {
        const size_t comma = std::min(list.find(',', from), list.size());
        Compared c;
        if (!parseCompared(list.substr(from, comma - from), &c)) {
          std::fprintf(stderr, "optimality_benchmark: --compare takes K:J[:c4][:refine][:sqp][:cont=R][:budget=S][:rate=M][:lag=S][:departure][:sps=N][:coarsest=N][:c3search][:gain=G][,...] "
                               "with K > 0 (K >= 0 with :c4), 0 < R < 1, S > 0, M >= 0\n");
          return 2;
        }
        compare.push_back(c);
        from = comma + 1;
      }
    }
    else if (!std::strcmp(argv[i], "--margin") && i + 1 < argc) margin = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--reference-margin") && i + 1 < argc) reference_margin = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--reference-rate-margin") && i + 1 < argc) options.rate_margin = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--shape-budget") && i + 1 < argc) shape_budget = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--continuation") && i + 1 < argc) continuation = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--refine-samples")) refine_samples = true;
    else if (!std::strcmp(argv[i], "--sqp")) sqp = true;
    else if (!std::strcmp(argv[i], "--shape-iterations") && i + 1 < argc) shape_iterations = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--screen") && i + 1 < argc) screen = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--departure-only")) departure_only = true;
    else if (!std::strcmp(argv[i], "--rate-margin") && i + 1 < argc) rate_margin = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--motor-lag") && i + 1 < argc) motor_lag = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--mu") && i + 1 < argc) options.mu_strategy = argv[++i];
    else if (!std::strcmp(argv[i], "--max-iter") && i + 1 < argc) options.max_iterations = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--first") && i + 1 < argc) first = std::atoi(argv[++i]);
    else {
      std::fprintf(stderr, "usage: optimality_benchmark [--random N] [--intervals N] [--all-guesses] [--no-lag] "
                           "[--max-tilt RAD] [--margin N] [--reference-margin N] [--reference-rate-margin K] [--shape-budget S] [--shape-iterations K] [--continuation R] [--refine-samples] [--sqp] [--screen N] [--departure-only] [--rate-margin K] [--motor-lag S] [--extra K] [--extra-yaw J] [--first N] [--verbose]\n");
      return 2;
    }
  }
  if (!(continuation > 0.0 && continuation < 1.0)) {
    std::fprintf(stderr, "optimality_benchmark: --continuation must be in (0, 1)\n");
    return 2;
  }
  if (options.intervals < 4) {
    std::fprintf(stderr, "optimality_benchmark: --intervals must be >= 4\n");
    return 2;
  }
  const VehicleParams vehicle;
  VehicleParams reference_vehicle = vehicle;  // the limits the reference keeps
  reference_vehicle.min_rotor_force += reference_margin;
  reference_vehicle.max_rotor_force -= reference_margin;
  if (!(reference_margin >= 0.0) || reference_vehicle.max_rotor_force <= reference_vehicle.min_rotor_force) {
    std::fprintf(stderr, "optimality_benchmark: --reference-margin must be >= 0 and leave a force range\n");
    return 2;
  }
  if (!(options.rate_margin >= 0.0)) {
    std::fprintf(stderr, "optimality_benchmark: --reference-rate-margin must be >= 0\n");
    return 2;
  }
  if (verbose) options.print_level = 5;

  PlannerOptions planner_options;
  planner_options.rotor_force_margin = margin;
  const GraspPlanner planner(vehicle, planner_options);
  PlannerOptions extended_options = planner_options;
  extended_options.shape.extra_control_points = extra;
  extended_options.shape.extra_yaw_points = extra_yaw;
  extended_options.shape.max_tilt = options.max_tilt;
  if (shape_budget > 0.0) extended_options.shape.time_budget = shape_budget;
  extended_options.shape.continuation = continuation;
  extended_options.shape.refine_samples = refine_samples;
  if (sqp) extended_options.shape.solver = ShapeSolver::kSqp;
  if (shape_iterations > 0) extended_options.shape.max_iterations = shape_iterations;
  if (screen >= 0.0) extended_options.shape.screen_rows = screen;
  extended_options.shape_approach = !departure_only;
  extended_options.shape.rate_margin = rate_margin;
  extended_options.shape.motor_lag = motor_lag;
  const GraspPlanner extended(vehicle, extended_options);
  std::vector<GraspPlanner> compared_planners;
  for (const Compared& c : compare) {
    PlannerOptions o = extended_options;
    o.shape.extra_control_points = c.k;
    o.shape.extra_yaw_points = c.j;
    if (c.c4) o.shape.continuity = TransferTrajectory::Continuity::kC4;
    if (c.refine) o.shape.refine_samples = true;
    if (c.sqp) o.shape.solver = ShapeSolver::kSqp;
    if (c.continuation > 0.0) o.shape.continuation = c.continuation;
    if (c.budget > 0.0) o.shape.time_budget = c.budget;
    if (c.rate_margin >= 0.0) o.shape.rate_margin = c.rate_margin;
    if (c.motor_lag >= 0.0) o.shape.motor_lag = c.motor_lag;
    if (c.departure) o.shape_approach = false;
    if (c.samples_per_span > 0) o.shape.samples_per_span = c.samples_per_span;
    if (c.coarsest > 0) o.shape.coarsest_points = c.coarsest;
    o.search_c3_transfers = c.c3search;
    if (c.stop_gain >= 0.0) o.shape.stop_gain = c.stop_gain;
    compared_planners.emplace_back(vehicle, o);
  }
  std::vector<std::vector<double>> compared_totals(compare.size()), compared_planning(compare.size());

  std::vector<benchmark::Scenario> scenarios;
  for (const benchmark::Scenario& s : benchmark::thesisScenarios(vehicle)) {
    // Global plans from the four guesses differ little; one per state set unless asked.
    if (all_guesses || s.name.find("hover-h") != std::string::npos) scenarios.push_back(s);
  }
  for (const benchmark::Scenario& s : benchmark::randomScenarios(vehicle, random_count, 42)) scenarios.push_back(s);
  if (static_cast<int>(scenarios.size()) > first) scenarios.resize(first);

  char rate_note[96] = "";
  if (options.rate_margin > 0.0) {
    std::snprintf(rate_note, sizeof rate_note, ", %g N s^2/rad^2 more per (rad/s)^2 of roll and pitch rate", options.rate_margin);
  }
  std::printf("quad_grasp optimality benchmark: %zu scenarios (global plans, %.0f N margin), reference by multiple "
              "shooting (%d intervals, RK4 x%d, IPOPT), rotor forces [%.0f, %.0f] N%s, tilt <= %.2f rad\n\n",
              scenarios.size(), margin, options.intervals, options.substeps, reference_vehicle.min_rotor_force,
              reference_vehicle.max_rotor_force, rate_note, options.max_tilt);
  std::printf("columns: our transfer's T and largest tilt (thesis search space%s); the minimum T with our\n"
              "winding, the other one, the better (free); our T / free%s; with the motor lag; solve times\n\n",
              extra > 0 ? ", then with the extra control points" : "", extra > 0 ? " for both" : "");
  std::printf("%-20s %-8s %7s %5s %7s %5s | %7s %7s %7s | %5s %5s | %7s %5s | %s\n", "scenario", "leg", "ours",
              "tilt", extra > 0 ? "+extra" : "", extra > 0 ? "tilt" : "", "planned", "other", "free", "ratio",
              extra > 0 ? "+ext" : "", lag ? "lag" : "", lag ? "ratio" : "", "solve [s], check");
  std::vector<Leg> legs;
  std::vector<double> totals, extended_totals, extended_planning;
  for (const benchmark::Scenario& s : scenarios) {
    PlanRequest request = s.request;
    request.mode = PlanMode::kGlobal;
    const PlanResult plan = planner.plan(request);
    if (!plan.success) {
      std::printf("%-22s planning failed: %s\n", s.name.c_str(), plan.message.c_str());
      continue;
    }
    totals.push_back(plan.totalDuration());
    PlanResult shaped_plan;
    if (extra > 0) {
      shaped_plan = extended.plan(request);
      if (shaped_plan.success) {
        extended_totals.push_back(shaped_plan.totalDuration());
        extended_planning.push_back(shaped_plan.planning_time);
      }
    }
    std::vector<PlanResult> compared_plans;
    for (size_t c = 0; c < compare.size(); ++c) {
      compared_plans.push_back(compared_planners[c].plan(request));
      if (!compared_plans.back().success) continue;
      compared_totals[c].push_back(compared_plans.back().totalDuration());
      compared_planning[c].push_back(compared_plans.back().planning_time);
    }
    for (int which = 0; which < 2; ++which) {
      const TransferTrajectory& transfer = which == 0 ? plan.approach : plan.depart;
      Leg leg;
      for (const PlanResult& p : compared_plans) {
        leg.compared.push_back(!p.success ? NAN : which == 0 ? p.approach.duration() : p.depart.duration());
      }
      leg.name = s.name;
      leg.ours = transfer.duration();
      leg.ours_tilt = maxTilt(vehicle, transfer);
      if (extra > 0 && shaped_plan.success) {
        const TransferTrajectory& t = which == 0 ? shaped_plan.approach : shaped_plan.depart;
        leg.shaped = t.duration();
        leg.shaped_tilt = maxTilt(vehicle, t);
      }
      const OcpGuess guess = optimality::guessFrom(vehicle, transfer, options.intervals);
      const BodyState& start = guess.nodes.front();
      BodyState end = guess.nodes.back();
      OcpOptions no_lag = options;
      no_lag.motor_time_constant = 0.0;
      leg.planned = optimality::solveMinTime(reference_vehicle, start, end, guess, no_lag);
      // The other winding: our spline with the end yaw a turn further, as the starting point.
      FlatBoundary a = FlatBoundary::fromFlatOutput(transfer.evaluate(0.0));
      FlatBoundary b = FlatBoundary::fromFlatOutput(transfer.evaluate(transfer.duration()));
      b.yaw += b.yaw >= a.yaw ? -2.0 * M_PI : 2.0 * M_PI;
      TransferTrajectory wound;
      wound.create(a, b, transfer.duration());
      OcpGuess other_guess = optimality::guessFrom(vehicle, wound, options.intervals);
      BodyState other_end = other_guess.nodes.back();
      leg.other = optimality::solveMinTime(reference_vehicle, start, other_end, other_guess, no_lag);
      if (lag) {
        OcpOptions with_lag = options;
        with_lag.motor_time_constant = kMotorTimeConstant;
        // Started from the better of the two windings' solutions, forces as states.
        const bool other_better = leg.other.verified() && (!leg.planned.verified() || leg.other.duration < leg.planned.duration);
        const OcpSolution& from = other_better ? leg.other : leg.planned;
        OcpGuess lag_guess = other_better ? other_guess : guess;
        BodyState lag_end = other_better ? other_end : end;
        if (from.verified()) {
          lag_guess.duration = from.duration;
          lag_guess.nodes = from.nodes;
          lag_guess.inputs = from.inputs;
          for (int k = 0; k <= options.intervals; ++k) {
            lag_guess.nodes[k].rotor_forces = from.inputs[std::min(k, options.intervals - 1)];
          }
        }
        lag_guess.nodes.front().rotor_forces = start.rotor_forces;
        lag_guess.nodes.back().rotor_forces = lag_end.rotor_forces;
        leg.lagged = optimality::solveMinTime(reference_vehicle, start, lag_end, lag_guess, with_lag);
      }
      const double free = leg.free();
      std::printf("%-20s %-8s %7.3f %5.2f %7.3f %5.2f | %7.3f %7.3f %7.3f | %5.2f %5.2f | %7.3f %5.2f | "
                  "%.2f %.2f %.2f%s%s%s\n",
                  s.name.c_str(), which == 0 ? "approach" : "depart", leg.ours, leg.ours_tilt, leg.shaped,
                  leg.shaped_tilt, leg.planned.duration, leg.other.duration, free, leg.ours / free,
                  leg.shaped / free, lag ? leg.lagged.duration : NAN,
                  lag && leg.lagged.verified() ? leg.ours / leg.lagged.duration : NAN, leg.planned.solve_time,
                  leg.other.solve_time, lag ? leg.lagged.solve_time : 0.0, mark(leg.planned), mark(leg.other),
                  lag ? mark(leg.lagged) : "");
      legs.push_back(leg);
    }
  }
  std::vector<double> ratios, lag_ratios, shaped_ratios;
  int verified = 0, lag_verified = 0;
  for (const Leg& l : legs) {
    ratios.push_back(l.ours / l.free());
    shaped_ratios.push_back(l.shaped / l.free());
    verified += std::isfinite(l.free());
    if (lag && l.lagged.verified()) {
      ++lag_verified;
      lag_ratios.push_back(l.ours / l.lagged.duration);
    }
  }
  std::printf("\n%zu transfers: reference verified for %d (no lag)%s\n", legs.size(), verified,
              lag ? (", " + std::to_string(lag_verified) + " (with the 20 ms motor lag)").c_str() : "");
  std::printf("median ratio of our transfer's T to the vehicle's minimum: %.2f (winding free)", median(ratios));
  if (lag) std::printf(", %.2f (motor lag)", median(lag_ratios));
  if (extra > 0) std::printf("; with %d extra control points: %.2f", extra, median(shaped_ratios));
  std::printf("\nmedian total maneuver time of our global plans: %.3f s", median(totals));
  if (extra > 0) {
    std::printf("; with %d extra control points: %.3f s (%.0f %% shorter), planning median %.0f ms", extra,
                median(extended_totals), 100.0 * (1.0 - median(extended_totals) / median(totals)),
                1e3 * median(extended_planning));
  }
  std::printf("\n");
  // The configurations of --compare, side by side with the thesis' space of this same run.
  for (size_t c = 0; c < compare.size(); ++c) {
    std::vector<double> r, r_lag;
    for (const Leg& l : legs) {
      r.push_back(l.compared[c] / l.free());
      if (lag && l.lagged.verified()) r_lag.push_back(l.compared[c] / l.lagged.duration);
    }
    const std::string lag_ratio = lag ? " (motor lag " + format2(median(r_lag)) + ")" : "";
    std::printf("%2d + %2d extra points (position + yaw)%s: median ratio %.2f%s, median total %.3f s (%.0f %% shorter), "
                "%zu of %zu plans, planning median %.0f ms\n",
                compare[c].k, compare[c].j, compare[c].label.c_str(), median(r), lag_ratio.c_str(),
                median(compared_totals[c]), 100.0 * (1.0 - median(compared_totals[c]) / median(totals)),
                compared_totals[c].size(), totals.size(), 1e3 * median(compared_planning[c]));
    std::sort(r.begin(), r.end());
    std::printf("  its ratios, sorted:");
    for (double x : r) std::printf(" %.2f", x);
    std::printf("\n");
  }
  return 0;
}
