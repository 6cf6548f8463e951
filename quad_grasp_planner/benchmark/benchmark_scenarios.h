// The planner benchmarks' scenarios (planner_benchmark, optimality_benchmark): the thesis cases (7.1 and
// 7.4 state sets, fixed and moving target, four guesses each) and a seeded set of random ones.
#pragma once

#include <string>
#include <vector>

#include "quad_grasp_planner/grasp_planner.h"

namespace quad_grasp_planner {
namespace benchmark {

struct Scenario {
  std::string name;
  PlanRequest request;
  bool thesis_case = false;
};

// 16 cases: {7.1, 7.4} x {target fixed, moving at 1 m/s} x {hover-h, moving-h, hover-v, moving-v} guesses.
std::vector<Scenario> thesisScenarios(const VehicleParams& vehicle);
// n random hover-to-hover grasps around a moving target, reproducible from the seed.
std::vector<Scenario> randomScenarios(const VehicleParams& vehicle, int n, unsigned seed);

// The q-quantile of v, linearly interpolated between order statistics (NaN when v is empty).
double quantile(std::vector<double> v, double q);

}  // namespace benchmark
}  // namespace quad_grasp_planner
