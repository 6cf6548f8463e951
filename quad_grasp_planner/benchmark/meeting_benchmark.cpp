// Meeting benchmark (issue #14): over the planner benchmark's scenarios, the free meeting (the target
// given at t = 0, the planner chooses t_g) against the fixed one (the thesis: the meeting point given),
// for the same target motion: the target passes the scenario's meeting point at the fixed plan's t_g, so
// the fixed plan is one of the free search's candidates. Then the latency of warm-started re-plans from
// the free plan's own states (what the mission's Replanner asks in flight: fixed mode with the flown
// closure and the remaining t_g and T_f, local mode when that is refused, 40 ms budget), 1 N margin.
//   rosrun quad_grasp_planner meeting_benchmark [--random N] [--extra K] [--extra-yaw J] [--c4] [--departure-only]
//          [--rate-margin K] [--motor-lag S] [--refine-samples] [--sqp] [--max-tilt RAD] [--samples-per-span N] [--coarsest N]
//          [--search-c3] [--stop-gain G] [--fallbacks]
// --extra, --extra-yaw and --c4 plan in the larger transfer space (PlannerOptions::shape), re-plans too:
// there each re-plan is made twice, cold and with the flown plan's departure as the guess (depart_guess).
// --samples-per-span, --coarsest, --search-c3 and --stop-gain as planner_benchmark's (the frontier's settings).
// --fallbacks lists why the fixed re-plans fell back to local mode: each refusal's message with its numbers
// left out, and how often (the guess's re-plans where there is a guess).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cctype>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "benchmark_scenarios.h"
#include "quad_grasp_planner/grasp_planner.h"

using namespace quad_grasp_planner;
using benchmark::quantile;


int main(int argc, char** argv) {
  int random_count = 24;
  bool list_fallbacks = false;
  PlannerOptions options;
  options.rotor_force_margin = 1.0;  // as plan_grasp_server in the pipeline
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--random") && i + 1 < argc) {
      random_count = std::atoi(argv[++i]);
    } else if (!std::strcmp(argv[i], "--extra") && i + 1 < argc) {
      options.shape.extra_control_points = std::clamp(std::atoi(argv[++i]), 0, TransferTrajectory::kMaxExtraControlPoints);
    } else if (!std::strcmp(argv[i], "--extra-yaw") && i + 1 < argc) {
      options.shape.extra_yaw_points = std::clamp(std::atoi(argv[++i]), 0, TransferTrajectory::kMaxExtraControlPoints);
    } else if (!std::strcmp(argv[i], "--c4")) {
      options.shape.continuity = TransferTrajectory::Continuity::kC4;
    } else if (!std::strcmp(argv[i], "--departure-only")) {
      options.shape_approach = false;
    } else if (!std::strcmp(argv[i], "--rate-margin") && i + 1 < argc) {
      options.shape.rate_margin = std::atof(argv[++i]);
    } else if (!std::strcmp(argv[i], "--motor-lag") && i + 1 < argc) {
      options.shape.motor_lag = std::atof(argv[++i]);
    } else if (!std::strcmp(argv[i], "--refine-samples")) {
      options.shape.refine_samples = true;
    } else if (!std::strcmp(argv[i], "--sqp")) {
      options.shape.solver = ShapeSolver::kSqp;
    } else if (!std::strcmp(argv[i], "--max-tilt") && i + 1 < argc) {
      options.max_tilt = std::atof(argv[++i]);  // as plan_grasp_server's plan_max_tilt
    } else if (!std::strcmp(argv[i], "--samples-per-span") && i + 1 < argc) {
      options.shape.samples_per_span = std::max(2, std::atoi(argv[++i]));
    } else if (!std::strcmp(argv[i], "--coarsest") && i + 1 < argc) {
      options.shape.coarsest_points = std::max(1, std::atoi(argv[++i]));
    } else if (!std::strcmp(argv[i], "--search-c3")) {
      options.search_c3_transfers = true;
    } else if (!std::strcmp(argv[i], "--stop-gain") && i + 1 < argc) {
      options.shape.stop_gain = std::max(0.0, std::atof(argv[++i]));
    } else if (!std::strcmp(argv[i], "--fallbacks")) {
      list_fallbacks = true;
    } else {
      std::fprintf(stderr, "usage: meeting_benchmark [--random N] [--extra K] [--extra-yaw J] [--c4] [--departure-only] [--rate-margin K] [--motor-lag S] [--refine-samples] [--sqp] [--max-tilt RAD] [--samples-per-span N] [--coarsest N] [--search-c3] [--stop-gain G] [--fallbacks]\n");
      return 2;
    }
  }
  const VehicleParams vehicle;
  const GraspPlanner planner(vehicle, options);
  std::vector<benchmark::Scenario> scenarios = benchmark::thesisScenarios(vehicle);
  for (auto& s : benchmark::randomScenarios(vehicle, random_count, 7)) scenarios.push_back(s);
  std::vector<double> fixed_total, free_total, gain, fixed_ms, free_ms;
  int both = 0, fixed_only = 0, free_only = 0, none = 0;
  struct Replans {
    int count = 0, fallback = 0, refused = 0;
    std::vector<double> ms, fixed_ms, depart;  // latency, the fixed-mode plans' own, T_f of the answers
    std::map<std::string, int> why;            // the fixed refusals' messages, numbers left out
  } cold, warm;
  const auto withoutNumbers = [](const std::string& m) {
    std::string out;
    for (size_t i = 0; i < m.size(); ++i) {
      const bool digit = std::isdigit(static_cast<unsigned char>(m[i])) ||
                         ((m[i] == '.' || m[i] == '-') && i + 1 < m.size() && std::isdigit(static_cast<unsigned char>(m[i + 1])));
      if (!digit) out += m[i];
      else if (out.empty() || out.back() != '#') out += '#';
    }
    return out;
  };
  const bool shaped = options.shape.extra_control_points > 0;
  std::printf("%-28s %10s %10s %8s %10s %10s\n", "scenario (global)", "fixed [s]", "free [s]", "free-fix", "fixed ms",
              "free ms");
  for (const benchmark::Scenario& s : scenarios) {
    PlanRequest fixed = s.request;
    fixed.mode = PlanMode::kGlobal;
    const PlanResult a = planner.plan(fixed);
    if (!a.success) {
      ++none;
      continue;
    }
    PlanRequest free = fixed;
    free.meeting = Meeting::kFree;
    free.target_position = fixed.target_position - fixed.target_velocity * a.graspTime();
    const PlanResult b = planner.plan(free);
    if (!b.success) {
      ++fixed_only;
      std::printf("%-28s %10.3f %10s\n", s.name.c_str(), a.totalDuration(), "FAILED");
      continue;
    }
    ++both;
    fixed_total.push_back(a.totalDuration());
    free_total.push_back(b.totalDuration());
    gain.push_back(b.totalDuration() - a.totalDuration());
    fixed_ms.push_back(1e3 * a.planning_time);
    free_ms.push_back(1e3 * b.planning_time);
    std::printf("%-28s %10.3f %10.3f %+8.3f %10.1f %10.1f\n", s.name.c_str(), a.totalDuration(), b.totalDuration(),
                b.totalDuration() - a.totalDuration(), 1e3 * a.planning_time, 1e3 * b.planning_time);
    // Re-plans from the free plan's own states every 0.1 s until 0.6 s before t_g (the commit time).
    for (double t = 0.1; t < b.graspTime() - 0.6; t += 0.1) {
      PlanRequest r = free;
      r.mode = PlanMode::kFixed;
      r.initial = FlatBoundary::fromFlatOutput(b.evaluate(vehicle, t).flat);
      r.target_position = free.target_position + free.target_velocity * t;
      r.guess = b.closure;
      r.grasp_time_guess = b.graspTime() - t;
      r.depart_duration_guess = b.depart_duration;
      r.time_budget = 0.04;
      // As the mission asks (fixed, then local), without and with the flown departure's shape as the guess.
      const auto replan = [&](PlanRequest q, Replans* into) {
        const auto start = std::chrono::steady_clock::now();
        PlanResult c = planner.plan(q);
        if (!c.success) {
          ++into->why[withoutNumbers(c.message)];
          ++into->fallback;
          q.mode = PlanMode::kLocal;
          c = planner.plan(q);
        } else {
          into->fixed_ms.push_back(1e3 * c.planning_time);
        }
        into->ms.push_back(1e3 * std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
        ++into->count;
        if (!c.success) ++into->refused;
        if (c.success) into->depart.push_back(c.depart_duration);
      };
      replan(r, &cold);
      if (shaped) {
        r.depart_guess = b.depart.freeShape();
        replan(r, &warm);
      }
    }
  }
  (void)free_only;
  std::printf("\n%d scenarios planned both ways (%d only with a fixed meeting, %d by neither)\n", both, fixed_only, none);
  std::printf("total maneuver time, median: fixed %.3f s, free %.3f s; free - fixed: median %+.3f s, max %+.3f s\n",
              quantile(fixed_total, 0.5), quantile(free_total, 0.5), quantile(gain, 0.5), quantile(gain, 1.0));
  std::printf("planning time, median (p95): fixed %.1f ms (%.1f), free %.1f ms (%.1f)\n", quantile(fixed_ms, 0.5),
              quantile(fixed_ms, 0.95), quantile(free_ms, 0.5), quantile(free_ms, 0.95));
  const auto report = [](const char* what, const Replans& r) {
    std::printf("re-plans in flight%s: %d, %d fell back to local mode, %d refused; latency median %.1f ms, p95 %.1f ms, "
                "max %.1f ms (fixed mode alone: median %.1f ms, p95 %.1f ms); T_f median %.3f s\n",
                what, r.count, r.fallback, r.refused, quantile(r.ms, 0.5), quantile(r.ms, 0.95), quantile(r.ms, 1.0),
                quantile(r.fixed_ms, 0.5), quantile(r.fixed_ms, 0.95), quantile(r.depart, 0.5));
  };
  report(shaped ? " (departure shaped from the thesis' one)" : "", cold);
  if (shaped) report(" (departure shaped from the flown one: PlanRequest::depart_guess)", warm);
  if (list_fallbacks) {
    const Replans& r = shaped ? warm : cold;
    std::vector<std::pair<int, std::string>> why;
    for (const auto& [message, n] : r.why) why.emplace_back(n, message);
    std::sort(why.rbegin(), why.rend());
    std::printf("\nwhy the fixed re-plans fell back to local mode (%d; numbers as #):\n", r.fallback);
    for (const auto& [n, message] : why) std::printf("%5d  %s\n", n, message.c_str());
  }
  return 0;
}
