// Helpers shared by the planner core tests: seeded random inputs and finite differences.
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <functional>
#include <random>
#include <string>

#include "quad_grasp_planner/closure.h"
#include "quad_grasp_planner/flat_map.h"
#include "quad_grasp_planner/grasp_planner.h"

namespace quad_grasp_planner {
namespace testing {

// Thesis 7.1/7.2: hover at (0, 4, 3) -> hover at (0, -4, 3), yaw -3 pi / 4, target at (0, 0, 0.478),
// a hovering horizontal closure as the guess.
inline PlanRequest thesisRequest(double target_speed, const std::string& mode) {
  PlanRequest r;
  r.initial.position = Eigen::Vector3d(0, 4, 3);
  r.final.position = Eigen::Vector3d(0, -4, 3);
  r.initial.yaw = r.final.yaw = -0.75 * M_PI;
  r.target_position = Eigen::Vector3d(0, 0, 0.478);
  r.target_velocity = Eigen::Vector3d(0, target_speed, 0);
  EXPECT_TRUE(parsePlanMode(mode, &r.mode)) << mode;
  r.guess.closure_class = ClosureClass::kHorizontal;
  r.guess.zeta = M_PI_2;
  r.guess.xi = M_PI - 0.75 * M_PI;  // hovering closure
  r.guess.duration = 0.1;
  return r;
}

// Seeds every randomised test runs over.
inline std::vector<unsigned> seeds() { return {1u, 2u, 3u, 5u, 8u, 13u, 21u, 34u}; }

class Random {
 public:
  explicit Random(unsigned seed) : engine_(seed) {}
  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(engine_); }
  Eigen::Vector3d vector(double magnitude) {
    return Eigen::Vector3d(uniform(-1, 1), uniform(-1, 1), uniform(-1, 1)) * magnitude;
  }

 private:
  std::mt19937 engine_;
};

// Section 6.6's example: the zeta_g = 0 horizontal closure (xi_g = 0.4, T_g = 0.2 s, direction +1) of a
// target at the origin, approached from hover at (0, -10, 2) and left to hover at (0, 10, 2), fixed mode.
inline ClosureParams section66Closure() {
  ClosureParams p;
  p.closure_class = ClosureClass::kHorizontal;
  p.zeta = 0.0;
  p.xi = 0.4;
  p.duration = 0.2;
  p.direction = 1;
  return p;
}

inline PlanRequest section66Request() {
  PlanRequest req;
  req.initial.position = Eigen::Vector3d(0, -10, 2);
  req.final.position = Eigen::Vector3d(0, 10, 2);
  req.mode = PlanMode::kFixed;
  req.guess = section66Closure();
  return req;
}

// MODE_TRANSFER between two points of that closure's circle: from its end back to its grasp point.
inline PlanRequest section66CircleTransfer(const VehicleParams& v) {
  const ClosureParams p = section66Closure();
  ClosureTrajectory circle;
  EXPECT_EQ(circle.create(v, p, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()), "");
  PlanRequest req;
  req.mode = PlanMode::kTransfer;
  req.initial = FlatBoundary::fromFlatOutput(circle.evaluate(p.duration));
  req.final = FlatBoundary::fromFlatOutput(circle.evaluate(0.0));
  return req;
}

// A moving flat boundary state (position within 3 m, velocity 1 m/s, acceleration 2 m/s^2, jerk 3 m/s^3,
// any yaw); with_snap: snap and yaw acceleration too (what only C^4 transfers keep).
inline FlatBoundary movingBoundary(Random& rng, bool with_snap = false) {
  FlatBoundary b;
  b.position = rng.vector(3.0);
  b.velocity = rng.vector(1.0);
  b.acceleration = rng.vector(2.0);
  b.jerk = rng.vector(3.0);
  b.yaw = rng.uniform(-3, 3);
  b.yaw_rate = rng.uniform(-1, 1);
  if (with_snap) {
    b.snap = rng.vector(5.0);
    b.yaw_acceleration = rng.uniform(-2, 2);
  }
  return b;
}

// A smooth flat trajectory: position a degree-6 polynomial and yaw a degree-4 polynomial in t, so
// every derivative is exact and non-trivial (non-hover).
struct PolynomialFlatTrajectory {
  Eigen::Matrix<double, 3, 7> p;  // position coefficients, column k multiplies t^k
  Eigen::Matrix<double, 1, 5> y;  // yaw coefficients

  explicit PolynomialFlatTrajectory(Random& rng, double scale = 1.0) {
    for (int k = 0; k < 7; ++k) p.col(k) = rng.vector(scale * (k == 0 ? 3.0 : 1.0 / (k + 1)));
    for (int k = 0; k < 5; ++k) y(k) = rng.uniform(-1.0, 1.0) * (k == 0 ? 3.0 : 0.5);
  }

  FlatOutput at(double t) const {
    FlatOutput f;
    Eigen::Vector3d* out[5] = {&f.position, &f.velocity, &f.acceleration, &f.jerk, &f.snap};
    for (int d = 0; d < 5; ++d) {
      Eigen::Vector3d v = Eigen::Vector3d::Zero();
      for (int k = d; k < 7; ++k) v += p.col(k) * falling(k, d) * std::pow(t, k - d);
      *out[d] = v;
    }
    double yd[3] = {0, 0, 0};
    for (int d = 0; d < 3; ++d) {
      for (int k = d; k < 5; ++k) yd[d] += y(k) * falling(k, d) * std::pow(t, k - d);
    }
    f.yaw = yd[0];
    f.yaw_rate = yd[1];
    f.yaw_acceleration = yd[2];
    return f;
  }

  static double falling(int k, int d) {
    double r = 1.0;
    for (int i = 0; i < d; ++i) r *= (k - i);
    return r;
  }
};

// Central finite difference of a vector-valued function of time.
template <typename F>
auto centralDifference(F f, double t, double h = 1e-5) -> decltype(f(t)) {
  return (f(t + h) - f(t - h)) / (2.0 * h);
}

}  // namespace testing
}  // namespace quad_grasp_planner
