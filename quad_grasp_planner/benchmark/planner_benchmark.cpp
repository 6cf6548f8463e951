// Planner benchmark: planning time and total maneuver time per mode over the thesis scenarios (7.1
// fixed and moving target, 7.4 second set of states, hovering and non-hovering guesses) and a seeded
// set of random scenarios, side by side with the thesis-faithful reference configuration.
//   rosrun quad_grasp_planner planner_benchmark [--random N] [--repeat K] [--mode M] [--no-reference]
//          [--extra K] [--extra-yaw J] [--shape-iterations K] [--c4] [--max-tilt RAD] [--screen N]
//          [--departure-only] [--rate-margin K] [--motor-lag S] [--continuation R] [--refine-samples] [--sqp] [--samples-per-span N] [--shape-budget S]
//          [--coarsest N] [--search-c3] [--stop-gain G]
// --extra and --extra-yaw plan in the larger transfer space (PlannerOptions::shape); --shape-iterations
// sets its SLSQP evaluations per round (ShapeOptions::max_iterations); --departure-only shapes only the
// departure (PlannerOptions::shape_approach false), --rate-margin is ShapeOptions::rate_margin, --motor-lag its motor_lag,
// --continuation ShapeOptions::continuation, --refine-samples ShapeOptions::refine_samples, --sqp
// ShapeOptions::solver kSqp (the planner's own SQP instead of NLopt's SLSQP),
// --samples-per-span ShapeOptions::samples_per_span, --shape-budget ShapeOptions::time_budget [s], --coarsest
// ShapeOptions::coarsest_points, --search-c3 PlannerOptions::search_c3_transfers (with --c4) and --stop-gain
// ShapeOptions::stop_gain.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "benchmark_scenarios.h"
#include "quad_grasp_planner/grasp_planner.h"

using namespace quad_grasp_planner;
using benchmark::quantile;
using benchmark::Scenario;
using benchmark::randomScenarios;
using benchmark::thesisScenarios;

namespace {

struct Stats {
  std::vector<double> planning, total;
  int failures = 0;
};


}  // namespace

int main(int argc, char** argv) {
  int random_count = 20, repeat = 1, extra = 0, extra_yaw = 0, shape_iterations = 0;
  bool c4 = false;  // C^4 transfers (ours only)
  double max_tilt = 0.0;  // > 0: PlannerOptions::max_tilt [rad] (ours only), as plan_grasp_server's plan_max_tilt
  double screen = -1.0;   // >= 0: ShapeOptions::screen_rows [N]
  bool departure_only = false;  // PlannerOptions::shape_approach false (ours only)
  double rate_margin = 0.0;     // ShapeOptions::rate_margin [N s^2/rad^2]
  double motor_lag = 0.0;       // ShapeOptions::motor_lag [s]
  double continuation = ShapeOptions().continuation;  // ShapeOptions::continuation
  bool refine_samples = false;  // ShapeOptions::refine_samples
  bool sqp = false;  // ShapeOptions::solver = kSqp
  int samples_per_span = 0;     // > 0: ShapeOptions::samples_per_span
  double shape_budget = 0.0;    // > 0: ShapeOptions::time_budget [s]
  int coarsest = 0;             // > 0: ShapeOptions::coarsest_points
  bool search_c3 = false;       // PlannerOptions::search_c3_transfers
  double stop_gain = -1.0;      // >= 0: ShapeOptions::stop_gain
  bool reference = true, verbose = false;
  std::string only_mode;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--random") && i + 1 < argc) random_count = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--repeat") && i + 1 < argc) repeat = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--no-reference")) reference = false;
    else if (!std::strcmp(argv[i], "--mode") && i + 1 < argc) only_mode = argv[++i];
    else if (!std::strcmp(argv[i], "--verbose")) verbose = true;
    else if (!std::strcmp(argv[i], "--extra") && i + 1 < argc) extra = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--extra-yaw") && i + 1 < argc) extra_yaw = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--shape-iterations") && i + 1 < argc) shape_iterations = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--c4")) c4 = true;
    else if (!std::strcmp(argv[i], "--max-tilt") && i + 1 < argc) max_tilt = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--screen") && i + 1 < argc) screen = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--departure-only")) departure_only = true;
    else if (!std::strcmp(argv[i], "--rate-margin") && i + 1 < argc) rate_margin = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--motor-lag") && i + 1 < argc) motor_lag = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--continuation") && i + 1 < argc) continuation = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--refine-samples")) refine_samples = true;
    else if (!std::strcmp(argv[i], "--sqp")) sqp = true;
    else if (!std::strcmp(argv[i], "--samples-per-span") && i + 1 < argc) samples_per_span = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--shape-budget") && i + 1 < argc) shape_budget = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--coarsest") && i + 1 < argc) coarsest = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--search-c3")) search_c3 = true;
    else if (!std::strcmp(argv[i], "--stop-gain") && i + 1 < argc) stop_gain = std::atof(argv[++i]);
    else {
      std::fprintf(stderr,
                   "usage: planner_benchmark [--random N] [--repeat K] [--mode fixed|local|global] [--no-reference] "
                   "[--extra K] [--extra-yaw J] [--shape-iterations K] [--c4] [--max-tilt RAD] [--screen N] [--departure-only] [--rate-margin K] [--motor-lag S] [--continuation R] [--refine-samples] [--sqp] [--samples-per-span N] [--shape-budget S] [--coarsest N] [--search-c3] [--stop-gain G] [--verbose]\n");
      return 2;
    }
  }
  if (!(continuation > 0.0 && continuation < 1.0)) {
    std::fprintf(stderr, "planner_benchmark: --continuation must be in (0, 1)\n");
    return 2;
  }
  const VehicleParams vehicle;
  std::vector<Scenario> scenarios = thesisScenarios(vehicle);
  for (const Scenario& s : randomScenarios(vehicle, random_count, 42)) scenarios.push_back(s);

  PlannerOptions fast;
  fast.time_budget = 5.0;
  PlannerOptions thesis = fast;
  fast.shape.extra_control_points = extra;
  fast.shape.extra_yaw_points = extra_yaw;  // ours only; the thesis reference keeps its transfers
  if (c4) fast.shape.continuity = TransferTrajectory::Continuity::kC4;
  if (max_tilt > 0.0) fast.max_tilt = max_tilt;
  if (screen >= 0.0) fast.shape.screen_rows = screen;
  if (shape_iterations > 0) fast.shape.max_iterations = shape_iterations;
  fast.shape_approach = !departure_only;
  fast.shape.rate_margin = rate_margin;
  fast.shape.motor_lag = motor_lag;
  fast.shape.continuation = continuation;
  fast.shape.refine_samples = refine_samples;
  if (sqp) fast.shape.solver = ShapeSolver::kSqp;
  if (samples_per_span > 0) fast.shape.samples_per_span = samples_per_span;
  if (shape_budget > 0.0) fast.shape.time_budget = shape_budget;
  if (coarsest > 0) fast.shape.coarsest_points = coarsest;
  fast.search_c3_transfers = search_c3;
  if (stop_gain >= 0.0) fast.shape.stop_gain = stop_gain;
  thesis.thesis_reference = true;
  thesis.time_budget = 600.0;
  thesis.search_threads = 1;  // the reference as it always ran: its global search's tasks in turn
  const GraspPlanner ours(vehicle, fast), reference_planner(vehicle, thesis);

  std::map<std::string, Stats> stats;
  std::map<std::string, double> totals;  // per scenario and mode, for the paired comparison
  std::map<std::string, double> planning;
  std::map<std::string, PlanResult> results;  // ours
  int global_worse = 0, global_better_than_local = 0, compared = 0;
  for (const Scenario& s : scenarios) {
    for (const char* mode : {"fixed", "local", "global"}) {
      if (!only_mode.empty() && only_mode != mode) continue;
      for (int pass = 0; pass < (reference ? 2 : 1); ++pass) {
        if (pass == 1 && !std::strcmp(mode, "global")) continue;  // the thesis method is local
        const GraspPlanner& planner = pass == 0 ? ours : reference_planner;
        PlanRequest req = s.request;
        parsePlanMode(mode, &req.mode);
        for (int k = 0; k < repeat; ++k) {
          const PlanResult r = planner.plan(req);
          const std::string key = std::string(mode) + (pass == 0 ? "" : " (thesis reference)");
          Stats& st = stats[key];
          if (!r.success) {
            ++st.failures;
            if (verbose) std::printf("  FAIL %-24s %-28s %s\n", s.name.c_str(), key.c_str(), r.message.c_str());
            continue;
          }
          st.planning.push_back(r.planning_time);
          st.total.push_back(r.totalDuration());
          if (k == 0) {
            totals[s.name + "|" + key] = r.totalDuration();
            planning[s.name + "|" + key] = r.planning_time;
            if (pass == 0) results[s.name + "|" + key] = r;
          }
          if (verbose && k == 0) {
            std::printf("  %-24s %-28s total %7.3f s  plan %8.2f ms  %5d evaluations  %s\n", s.name.c_str(),
                        key.c_str(), r.totalDuration(), 1e3 * r.planning_time, r.evaluations,
                        toString(r.closure.closure_class));
          }
        }
      }
    }
    const auto g = totals.find(s.name + "|global"), l = totals.find(s.name + "|local");
    if (g != totals.end() && l != totals.end()) {
      ++compared;
      if (g->second > l->second + 1e-3) ++global_worse;
      if (g->second < l->second - 1e-3) ++global_better_than_local;
    }
  }

  std::printf("\nquad_grasp planner benchmark: %zu scenarios (%d thesis cases, %d random), %d repeat(s), "
              "table 7.1 vehicle, %u cores (ours: the global search's tasks on as many threads, a fixed meeting's "
              "two transfers shaped on two; the reference: one thread), %d extra transfer control points%s\n\n", scenarios.size(), 16, random_count,
              repeat, std::max(1u, std::thread::hardware_concurrency()), extra, c4 ? ", C^4 transfers" : "");
  std::printf("%-30s %6s %6s %12s %12s %14s\n", "mode", "plans", "fails", "median [ms]", "p95 [ms]",
              "median T [s]");
  for (const auto& [key, st] : stats) {
    std::printf("%-30s %6zu %6d %12.2f %12.2f %14.3f\n", key.c_str(), st.planning.size(), st.failures,
                1e3 * quantile(st.planning, 0.5), 1e3 * quantile(st.planning, 0.95), quantile(st.total, 0.5));
  }
  std::vector<double> finalise;
  for (const auto& [key, r] : results) finalise.push_back(r.planning_time - r.search_time);
  std::printf("of which our finalisation (dense check at 1 ms, repair, sampling): median %.2f ms\n",
              1e3 * quantile(finalise, 0.5));
  if (compared > 0) {
    std::printf("\nglobal vs local (ours), per scenario: %d compared, global better on %d, worse on %d\n",
                compared, global_better_than_local, global_worse);
  }
  if (reference) {
    for (const char* mode : {"fixed", "local"}) {
      std::vector<double> speedups, gains;
      for (const Scenario& s : scenarios) {
        const auto a = totals.find(s.name + "|" + mode);
        const auto b = totals.find(s.name + "|" + mode + " (thesis reference)");
        if (a == totals.end() || b == totals.end()) continue;
        gains.push_back(b->second - a->second);
      }
      if (gains.empty()) continue;
      const Stats& ours_stats = stats[mode];
      const Stats& ref_stats = stats[std::string(mode) + " (thesis reference)"];
      std::printf("%s: median planning-time speed-up over the thesis reference %.1fx; total time "
                  "(reference - ours) median %+.3f s, min %+.3f s over %zu paired scenarios\n",
                  mode, quantile(ref_stats.planning, 0.5) / quantile(ours_stats.planning, 0.5),
                  quantile(gains, 0.5), gains.empty() ? NAN : *std::min_element(gains.begin(), gains.end()),
                  gains.size());
    }
    // The thesis' non-hovering guesses, where its local search stalls (sections 7.3-7.4): global against
    // the reference's local run.
    int stalled = 0, better = 0;
    std::vector<double> stall_gains, stall_ratios;
    for (const Scenario& s : scenarios) {
      if (!s.thesis_case || s.name.find("moving-") == std::string::npos) continue;
      const auto g = totals.find(s.name + "|global"), ref = totals.find(s.name + "|local (thesis reference)");
      if (g == totals.end() || ref == totals.end()) continue;
      ++stalled;
      if (g->second < ref->second - 1e-3) ++better;
      stall_gains.push_back(ref->second - g->second);
      stall_ratios.push_back(planning[s.name + "|local (thesis reference)"] / planning[s.name + "|global"]);
    }
    if (stalled > 0) std::printf("thesis non-hovering guesses: global beats the reference's local search on %d of %d, by %+.3f s "
                "(median, min %+.3f s), in %.1fx less planning time (median)\n",
                better, stalled, quantile(stall_gains, 0.5),
                stall_gains.empty() ? NAN : *std::min_element(stall_gains.begin(), stall_gains.end()),
                quantile(stall_ratios, 0.5));
    int global_vs_ref = 0, global_worse_than_ref = 0;
    for (const Scenario& s : scenarios) {
      const auto g = totals.find(s.name + "|global"), ref = totals.find(s.name + "|local (thesis reference)");
      if (g == totals.end() || ref == totals.end()) continue;
      ++global_vs_ref;
      if (g->second > ref->second + 1e-3) ++global_worse_than_ref;
    }
    if (global_vs_ref > 0) {
      std::printf("global vs the reference's local search, per scenario: %d compared, worse on %d\n", global_vs_ref,
                  global_worse_than_ref);
    }
    // At equal total maneuver time: how long our local search takes to first hold a plan as short as
    // the reference's final one (from its anytime profile), plus our own dense check and sampling.
    std::vector<double> to_target, ratios;
    for (const Scenario& s : scenarios) {
      const auto ours_it = results.find(s.name + "|local");
      const auto ref_total = totals.find(s.name + "|local (thesis reference)");
      if (ours_it == results.end() || ref_total == totals.end()) continue;
      const PlanResult& r = ours_it->second;
      for (const PlanResult::Improvement& step : r.progress) {
        if (step.total > ref_total->second + 1e-3) continue;
        const double t = step.time + (r.planning_time - r.search_time);
        to_target.push_back(t);
        ratios.push_back(planning[s.name + "|local (thesis reference)"] / t);
        break;
      }
    }
    if (!ratios.empty()) std::printf("local, at equal total time: ours reaches the reference's total in %.2f ms (median, with its "
                "dense check and sampling), %.1fx faster (median of %zu paired ratios, min %.1fx)\n",
                1e3 * quantile(to_target, 0.5), quantile(ratios, 0.5), ratios.size(),
                ratios.empty() ? NAN : *std::min_element(ratios.begin(), ratios.end()));
  }
  return 0;
}
