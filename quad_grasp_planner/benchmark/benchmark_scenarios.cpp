#include "benchmark_scenarios.h"

#include <algorithm>
#include <cmath>
#include <random>

namespace quad_grasp_planner {
namespace benchmark {
namespace {

FlatBoundary hoverAt(double x, double y, double z, double yaw) {
  FlatBoundary b;
  b.position = Eigen::Vector3d(x, y, z);
  b.yaw = yaw;
  return b;
}

}  // namespace

std::vector<Scenario> thesisScenarios(const VehicleParams& v) {
  std::vector<Scenario> out;
  const double beta = v.gripper_zenith;
  struct StateSet {
    const char* name;
    FlatBoundary initial, final;
  } sets[] = {{"7.1", hoverAt(0, 4, 3, -0.75 * M_PI), hoverAt(0, -4, 3, -0.75 * M_PI)},
              {"7.4", hoverAt(-1, 4, 3, 0.0), hoverAt(3, -4, 3, M_PI_2)}};
  for (const StateSet& set : sets) {
    for (double speed : {0.0, 1.0}) {
      struct Guess {
        const char* name;
        ClosureParams p;
      };
      ClosureParams hover_h, moving_h, hover_v, moving_v;
      hover_h.closure_class = moving_h.closure_class = ClosureClass::kHorizontal;
      hover_v.closure_class = moving_v.closure_class = ClosureClass::kVertical;
      for (ClosureParams* p : {&hover_h, &moving_h, &hover_v, &moving_v}) {
        p->zeta = M_PI_2;
        p->xi = M_PI - beta;
        p->duration = v.min_grasp_duration;
      }
      moving_h.xi = M_PI - beta - 0.3;
      moving_v.xi = M_PI - beta - 0.1;
      moving_v.xi_rate = -0.1;
      for (const Guess& g : {Guess{"hover-h", hover_h}, Guess{"moving-h", moving_h},
                             Guess{"hover-v", hover_v}, Guess{"moving-v", moving_v}}) {
        Scenario s;
        s.name = std::string(set.name) + (speed > 0 ? " moving " : " fixed ") + g.name;
        s.request.initial = set.initial;
        s.request.final = set.final;
        s.request.target_position = Eigen::Vector3d(0, 0, 0.478);
        s.request.target_velocity = Eigen::Vector3d(0, speed, 0);
        s.request.guess = g.p;
        s.thesis_case = true;
        out.push_back(s);
      }
    }
  }
  return out;
}

std::vector<Scenario> randomScenarios(const VehicleParams& v, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Scenario> out;
  for (int i = 0; i < n; ++i) {
    Scenario s;
    s.name = "random " + std::to_string(i);
    s.request.initial = hoverAt(4 * u(rng), 4 + 2 * u(rng), 3 + u(rng), M_PI * u(rng));
    s.request.final = hoverAt(4 * u(rng), -4 + 2 * u(rng), 3 + u(rng), M_PI * u(rng));
    s.request.target_position = Eigen::Vector3d(u(rng), u(rng), 0.5 + 0.3 * u(rng));
    s.request.target_velocity = Eigen::Vector3d(u(rng), u(rng), 0.0);
    s.request.guess.closure_class = ClosureClass::kHorizontal;
    s.request.guess.zeta = M_PI * u(rng);
    s.request.guess.xi = M_PI - v.gripper_zenith;
    s.request.guess.duration = v.min_grasp_duration;
    out.push_back(s);
  }
  return out;
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const double idx = q * (v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(idx)), hi = std::min(v.size() - 1, lo + 1);
  return v[lo] + (idx - lo) * (v[hi] - v[lo]);
}

}  // namespace benchmark
}  // namespace quad_grasp_planner
