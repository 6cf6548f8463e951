// A small transfer shaping problem for the derivative gtests (test_shape_optimisation's Jacobian,
// test_optimality's Hessian): across a room, the thesis' shape refitted to 5 + 3 interior points, every
// point moved at random, at 4 samples per span.
#pragma once

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "quad_grasp_planner/transfer.h"
#include "quad_grasp_planner/vehicle_params.h"
#include "shape_constraints.h"
#include "test_utils.h"

namespace quad_grasp_planner {
namespace testing {

class ShapeTestProblem {
 public:
  static constexpr int kExtra = 5, kExtraYaw = 3;
  explicit ShapeTestProblem(unsigned seed) : rng(seed), constraints(&vehicle, &a, &b, kExtra, kExtraYaw, std::cos(1.2)) {
    a.position = Eigen::Vector3d(0, 3, 2);
    b.position = Eigen::Vector3d(1, -3, 2.5);
    b.velocity = Eigen::Vector3d(0, -1, 0);
    b.yaw = 0.8;
    TransferTrajectory thesis;
    valid = thesis.create(a, b, 2.5);
    const TransferTrajectory fitted = thesis.withExtraPoints(kExtra, kExtraYaw);
    constraints.grid = detail::sampleGrid(4 + kExtra, 2 + kExtraYaw, 4);
    constraints.prepareBasis();
    z.assign(n, 0.0);
    z[0] = 2.5;
    for (int i = 0; i < kExtra; ++i) {
      for (int k = 0; k < 3; ++k) z[1 + 3 * i + k] = fitted.interiorPoints()(i, k) + rng.uniform(-0.1, 0.1);
    }
    for (int i = 0; i < kExtraYaw; ++i) z[1 + 3 * kExtra + i] = fitted.interiorYaw()(i) + rng.uniform(-0.2, 0.2);
  }
  ShapeTestProblem(const ShapeTestProblem&) = delete;  // the constraints point at the members
  ShapeTestProblem& operator=(const ShapeTestProblem&) = delete;

  const VehicleParams vehicle;
  FlatBoundary a, b;
  Random rng;  // (the points' moves drawn first)
  detail::ShapeConstraints constraints;
  const int n = 1 + 3 * kExtra + kExtraYaw;
  std::vector<double> z;
  bool valid = false;  // the thesis' transfer was made
  int rows() const { return detail::kPerSample * static_cast<int>(constraints.grid.size()); }
  // z moved by +-h (relative, at least h absolute) in variable j: a central difference's two points.
  std::pair<std::vector<double>, std::vector<double>> around(int j, double h) const {
    std::pair<std::vector<double>, std::vector<double>> points(z, z);
    const double step = h * std::max(1.0, std::abs(z[j]));
    points.first[j] += step;
    points.second[j] -= step;
    return points;
  }
  double step(int j, double h) const { return h * std::max(1.0, std::abs(z[j])); }
};

}  // namespace testing
}  // namespace quad_grasp_planner
