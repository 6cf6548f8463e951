// How short the planner's transfer space can get: min T over the shape of a transfer with K extra
// position and J extra yaw control points, solved by IPOPT on exactly the shape optimisation's sampled
// constraints and Jacobian (src/shape_constraints.h), from the thesis' shape. A benchmark of the search
// space, not of our search: it tells how much a better solver than SLSQP could gain, and where the
// uniform-knot spline space itself stops (issue #12).
//   rosrun quad_grasp_planner spline_space_benchmark [--scenario I] [--leg approach|depart] [--margin N]
//          [--points K:J,...] [--samples S] [--from-reference [--stretch F] [--lag] [--dump-reference CSV]]
//          [--free-knots] [--exact-hessian]
// --from-reference starts each shape instead from the vehicle's own minimum-time trajectory between the
// same boundary states (min_time_ocp.h, within the same margin), least-squares fitted to the spline
// space at F times its duration (1.1): whether the space stops short because SLSQP and IPOPT start far
// from the optimum, or because the space cannot hold it.
// --lag takes the reference with the simulator's 20 ms motor lag (forces continuous); --dump-reference
// writes its nodes and forces as CSV. --free-knots solves each shape once more from its optimum with the
// position spline's knots free too (the span widths as variables): whether non-uniform knots hold what
// uniform ones cannot. With --from-reference the knots then start where the reference's forces change.
// --exact-hessian gives IPOPT the Lagrangian's Hessian (shape_hessian.h) instead of its limited-memory
// quasi-Newton one (not with --free-knots): whether second-order information shortens the search.
// Scenario I is the optimality benchmark's (0-3 the thesis state sets, 4-9 its random ones).
#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <numeric>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "benchmark_scenarios.h"
#include "min_time_ocp.h"
#include "quad_grasp_planner/grasp_planner.h"
#include "quad_grasp_planner/min_time_transfer.h"
#include "quad_grasp_planner/shape_optimisation.h"
#include "shape_constraints.h"
#include "shape_hessian.h"

using namespace quad_grasp_planner;

namespace {

// min T s.t. c(z) <= 0: ShapeConstraints as an IPOPT problem (dense Jacobian, quasi-Newton Hessian).
// With free knots (FreeKnots given), x = (z, w_1..w_(spans-1)): w the widths of the position spline's knot
// spans relative to the first one's, bounded to [0.05, 20], started from the constraints' own knots. The
// samples follow the knots (as many per span); the widths' columns come by forward differences.
class SplineSpace : public Ipopt::TNLP {
 public:
  struct FreeKnots {
    int spans = 0, yaw_spans = 0, samples = 0;
  };
  SplineSpace(detail::ShapeConstraints* c, std::vector<double> start, std::optional<FreeKnots> knots = std::nullopt,
              bool exact_hessian = false)
      : c_(c), x_(std::move(start)), shape_(x_.size()), knots_(knots), exact_hessian_(exact_hessian && !knots) {
    if (!knots_) return;
    x_.resize(shape_ + knots_->spans - 1, 1.0);
    if (static_cast<int>(c_->span_widths.size()) == knots_->spans) {
      for (int k = 1; k < knots_->spans; ++k) x_[shape_ + k - 1] = c_->span_widths[k] / c_->span_widths[0];
    }
    setKnots(x_.data());
  }
  const std::vector<double>& solution() const { return x_; }

  bool get_nlp_info(Ipopt::Index& n, Ipopt::Index& m, Ipopt::Index& nnz_j, Ipopt::Index& nnz_h,
                    IndexStyleEnum& style) override {
    n = static_cast<Ipopt::Index>(x_.size());
    m = static_cast<Ipopt::Index>(detail::kPerSample * c_->grid.size());
    nnz_j = n * m;
    nnz_h = exact_hessian_ ? n * (n + 1) / 2 : 0;
    style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Ipopt::Index n, Ipopt::Number* xl, Ipopt::Number* xu, Ipopt::Index m, Ipopt::Number* gl,
                       Ipopt::Number* gu) override {
    for (Ipopt::Index i = 0; i < n; ++i) xl[i] = -2e19, xu[i] = 2e19;
    xl[0] = 0.05;
    xu[0] = 30.0;
    for (Ipopt::Index i = static_cast<Ipopt::Index>(shape_); i < n; ++i) xl[i] = 0.05, xu[i] = 20.0;
    for (Ipopt::Index j = 0; j < m; ++j) gl[j] = -2e19, gu[j] = 0.0;
    return true;
  }
  bool get_starting_point(Ipopt::Index n, bool, Ipopt::Number* x, bool, Ipopt::Number*, Ipopt::Number*, Ipopt::Index,
                          bool, Ipopt::Number*) override {
    std::copy_n(x_.begin(), n, x);
    return true;
  }
  bool eval_f(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Number& f) override {
    f = x[0];
    return true;
  }
  bool eval_grad_f(Ipopt::Index n, const Ipopt::Number*, bool, Ipopt::Number* g) override {
    std::fill(g, g + n, 0.0);
    g[0] = 1.0;
    return true;
  }
  bool eval_g(Ipopt::Index, const Ipopt::Number* x, bool, Ipopt::Index, Ipopt::Number* g) override {
    setKnots(x);
    c_->constraints(x, g);
    return true;
  }
  bool eval_jac_g(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Index m, Ipopt::Index, Ipopt::Index* row,
                  Ipopt::Index* col, Ipopt::Number* values) override {
    if (values == nullptr) {
      for (Ipopt::Index r = 0; r < m; ++r) {
        for (Ipopt::Index k = 0; k < n; ++k) row[r * n + k] = r, col[r * n + k] = k;
      }
      return true;
    }
    std::vector<double> g(m);
    if (!knots_) {
      c_->constraints(x, g.data(), values);
      return true;
    }
    setKnots(x);
    c_->prepareBasis();  // the basis moves with the knots
    const size_t shape = shape_;
    std::vector<double> shape_jac(m * shape), gh(m), xh(x, x + n);
    c_->constraints(x, g.data(), shape_jac.data());
    for (Ipopt::Index r = 0; r < m; ++r) std::copy_n(&shape_jac[r * shape], shape, values + r * n);
    for (Ipopt::Index i = static_cast<Ipopt::Index>(shape_); i < n; ++i) {
      const double h = 1e-6 * std::max(1.0, x[i]);
      xh[i] = x[i] + h;
      setKnots(xh.data());
      c_->constraints(xh.data(), gh.data());
      for (Ipopt::Index r = 0; r < m; ++r) values[r * n + i] = (gh[r] - g[r]) / h;
      xh[i] = x[i];
    }
    setKnots(x);
    return true;
  }
  // The Lagrangian's Hessian (lower triangle, dense): the objective T is linear, so lambda' d2c/dz2 alone.
  bool eval_h(Ipopt::Index n, const Ipopt::Number* x, bool, Ipopt::Number, Ipopt::Index, const Ipopt::Number* lambda,
              bool, Ipopt::Index, Ipopt::Index* row, Ipopt::Index* col, Ipopt::Number* values) override {
    if (!exact_hessian_) return false;
    if (values == nullptr) {
      for (Ipopt::Index r = 0, e = 0; r < n; ++r) {
        for (Ipopt::Index k = 0; k <= r; ++k, ++e) row[e] = r, col[e] = k;
      }
      return true;
    }
    Eigen::MatrixXd H;
    benchmark::lagrangianHessian(c_, x, lambda, &H);
    for (Ipopt::Index r = 0, e = 0; r < n; ++r) {
      for (Ipopt::Index k = 0; k <= r; ++k, ++e) values[e] = H(r, k);
    }
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn, Ipopt::Index n, const Ipopt::Number* x, const Ipopt::Number*,
                         const Ipopt::Number*, Ipopt::Index, const Ipopt::Number*, const Ipopt::Number*, Ipopt::Number,
                         const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    x_.assign(x, x + n);
    setKnots(x);
  }

 private:
  // The constraints' knots and samples for the widths in x (free knots only).
  void setKnots(const double* x) {
    if (!knots_) return;
    const int spans = knots_->spans;
    c_->span_widths.assign(spans, 1.0);
    std::copy_n(x + shape_, spans - 1, c_->span_widths.begin() + 1);
    c_->grid = detail::sampleGrid(spans, knots_->yaw_spans, knots_->samples,
                                  TransferTrajectory::spanStarts(c_->span_widths));
  }

  detail::ShapeConstraints* c_;
  std::vector<double> x_;
  size_t shape_;  // the shape's variables (T, points, yaw) at the front of x
  std::optional<FreeKnots> knots_;
  bool exact_hessian_ = false;
};

// The optimisation's z = (T, interior points, interior yaw) of a transfer's shape, at duration T.
std::vector<double> shapeVector(const TransferTrajectory& t, double T) {
  const int k = static_cast<int>(t.interiorPoints().rows()), j = static_cast<int>(t.interiorYaw().rows());
  std::vector<double> z(1 + 3 * k + j);
  z[0] = T;
  for (int i = 0; i < k; ++i) {
    for (int q = 0; q < 3; ++q) z[1 + 3 * i + q] = t.interiorPoints()(i, q);
  }
  for (int i = 0; i < j; ++i) z[1 + 3 * k + i] = t.interiorYaw()(i);
  return z;
}

}  // namespace

int main(int argc, char** argv) {
  int scenario = 0, samples = 6;
  bool depart = false, from_reference = false, free_knots = false, lag = false, exact_hessian = false;
  double stretch = 1.1;
  std::string dump;  // --dump-reference FILE: the reference's nodes and inputs as CSV
  double margin = 1.0;
  std::vector<std::pair<int, int>> points = {{4, 0}, {4, 4}, {8, 8}, {12, 12}, {16, 8}};
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--scenario") && i + 1 < argc) scenario = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--leg") && i + 1 < argc) depart = !std::strcmp(argv[++i], "depart");
    else if (!std::strcmp(argv[i], "--margin") && i + 1 < argc) margin = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--samples") && i + 1 < argc) samples = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--from-reference")) from_reference = true;
    else if (!std::strcmp(argv[i], "--stretch") && i + 1 < argc) stretch = std::atof(argv[++i]);
    else if (!std::strcmp(argv[i], "--dump-reference") && i + 1 < argc) dump = argv[++i];
    else if (!std::strcmp(argv[i], "--free-knots")) free_knots = true;
    else if (!std::strcmp(argv[i], "--lag")) lag = true;
    else if (!std::strcmp(argv[i], "--exact-hessian")) exact_hessian = true;
    else if (!std::strcmp(argv[i], "--points") && i + 1 < argc) {
      points.clear();
      for (const char* c = argv[++i]; *c != '\0';) {
        int k = 0, j = 0, used = 0;
        if (std::sscanf(c, "%d:%d%n", &k, &j, &used) != 2 || k < 0 || j < 0 ||
            k > TransferTrajectory::kMaxExtraControlPoints || j > TransferTrajectory::kMaxExtraControlPoints) {
          std::fprintf(stderr, "spline_space_benchmark: --points takes K:J[,K:J...] with K, J in [0, %d]\n",
                       TransferTrajectory::kMaxExtraControlPoints);
          return 2;
        }
        points.emplace_back(k, j);
        c += used;
        if (*c == ',') ++c;
      }
    } else {
      std::fprintf(stderr, "usage: spline_space_benchmark [--scenario I] [--leg approach|depart] [--margin N] "
                           "[--points K:J,...] [--samples S] [--from-reference [--stretch F] [--lag] "
                           "[--dump-reference CSV]] [--free-knots] [--exact-hessian]\n");
      return 2;
    }
  }
  const VehicleParams vehicle;
  PlannerOptions options;
  options.rotor_force_margin = margin;
  std::vector<benchmark::Scenario> scenarios;
  for (const benchmark::Scenario& s : benchmark::thesisScenarios(vehicle)) {
    if (s.name.find("hover-h") != std::string::npos) scenarios.push_back(s);
  }
  for (const benchmark::Scenario& s : benchmark::randomScenarios(vehicle, 6, 42)) scenarios.push_back(s);
  if (scenario < 0 || scenario >= static_cast<int>(scenarios.size())) {
    std::fprintf(stderr, "spline_space_benchmark: --scenario must be in [0, %zu]\n", scenarios.size() - 1);
    return 2;
  }
  PlanRequest request = scenarios[scenario].request;
  request.mode = PlanMode::kGlobal;
  const PlanResult plan = GraspPlanner(vehicle, options).plan(request);
  if (!plan.success) {
    std::fprintf(stderr, "spline_space_benchmark: planning failed: %s\n", plan.message.c_str());
    return 1;
  }
  const TransferTrajectory& thesis = depart ? plan.depart : plan.approach;
  const FlatBoundary a = FlatBoundary::fromFlatOutput(thesis.evaluate(0.0));
  const FlatBoundary b = FlatBoundary::fromFlatOutput(thesis.evaluate(thesis.duration()));
  VehicleParams planning = vehicle;
  planning.min_rotor_force += margin;
  planning.max_rotor_force -= margin;
  // --from-reference: start every shape from the vehicle's minimum-time trajectory (the multiple-shooting
  // reference within the same margin), fitted and stretched in time: where the spline space stops when the
  // local solver starts next to the true optimum.
  std::vector<Eigen::Vector3d> ref_p;
  std::vector<double> ref_yaw;
  std::vector<Eigen::Vector4d> ref_u;  // its rotor forces per interval
  double ref_T = 0.0;
  if (from_reference) {
    const optimality::OcpOptions o;
    const int N = o.intervals;
    const optimality::OcpGuess guess = optimality::guessFrom(vehicle, thesis, N);
    optimality::OcpSolution sol = optimality::solveMinTime(planning, guess.nodes.front(), guess.nodes.back(), guess, o);
    if (lag) {
      // The simulator's 20 ms motor lag: the forces become states, continuous from our plan's at both ends.
      optimality::OcpOptions with_lag = o;
      with_lag.motor_time_constant = 0.02;
      optimality::OcpGuess lag_guess = guess;
      if (sol.verified()) {
        lag_guess.duration = sol.duration;
        lag_guess.nodes = sol.nodes;
        lag_guess.inputs = sol.inputs;
        for (int q = 0; q <= N; ++q) lag_guess.nodes[q].rotor_forces = sol.inputs[std::min(q, N - 1)];
      }
      lag_guess.nodes.front().rotor_forces = guess.nodes.front().rotor_forces;
      lag_guess.nodes.back().rotor_forces = guess.nodes.back().rotor_forces;
      std::printf("reference within the margin without the lag: %.3f s\n", sol.duration);
      sol = optimality::solveMinTime(planning, guess.nodes.front(), guess.nodes.back(), lag_guess, with_lag);
    }
    std::printf("reference within the margin: %.3f s (%s%s)\n", sol.duration, sol.status.c_str(),
                sol.verified() ? ", verified" : ", NOT verified");
    if (!dump.empty()) {
      FILE* f = std::fopen(dump.c_str(), "w");
      if (f == nullptr) {
        std::fprintf(stderr, "spline_space_benchmark: cannot write %s\n", dump.c_str());
        return 1;
      }
      std::fprintf(f, "t,x,y,z,vx,vy,vz,tilt,wx,wy,wz,F1,F2,F3,F4\n");
      for (int i = 0; i <= N; ++i) {
        const optimality::BodyState& n = sol.nodes[i];
        const Eigen::Vector4d u = sol.inputs[std::min(i, N - 1)];
        std::fprintf(f, "%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f,%.3f\n",
                     sol.duration * i / N, n.position.x(), n.position.y(), n.position.z(), n.velocity.x(),
                     n.velocity.y(), n.velocity.z(), optimality::tiltOf(n.attitude), n.omega_B.x(), n.omega_B.y(),
                     n.omega_B.z(), u(0), u(1), u(2), u(3));
      }
      std::fclose(f);
    }
    ref_T = sol.duration;
    ref_u = sol.inputs;
    if (lag) {  // the forces themselves, not the commands
      for (int q = 0; q < N; ++q) ref_u[q] = sol.nodes[q].rotor_forces;
    }
    double previous = a.yaw;
    // Dense samples: each interval integrated from its node in tenths.
    std::vector<optimality::BodyState> dense;
    const double h = sol.duration / N;
    for (int i = 0; i < N; ++i) {
      for (int q = 0; q < 10; ++q) {
        dense.push_back(q == 0 ? sol.nodes[i]
                               : optimality::integrate(planning, sol.nodes[i], {sol.inputs[i]}, 0.1 * q * h, 1e-4,
                                                       lag ? 0.02 : 0.0));
      }
    }
    dense.push_back(sol.nodes.back());
    for (const optimality::BodyState& n : dense) {
      ref_p.push_back(n.position);
      double y = 0.0;
      flatYawFromRotation(n.attitude.toRotationMatrix(), &y);
      y += 2.0 * M_PI * std::round((previous - y) / (2.0 * M_PI));
      ref_yaw.push_back(y);
      previous = y;
    }
    std::printf("fitted yaw ends at %.3f rad, the boundary's %.3f\n", ref_yaw.back(), b.yaw);
  }
  std::printf("%s, %s: thesis' space %.3f s (%.0f N margin; rotor limits and tilt <= 1.2 rad at %d samples per "
              "span)\n\n%7s %7s %9s %7s %16s %s\n",
              scenarios[scenario].name.c_str(), depart ? "depart" : "approach", thesis.duration(), margin, samples,
              "points", "yaw", "T [s]", "ratio", "dense viol. [N]", "IPOPT");
  for (const auto& [k, j] : points) {
    detail::ShapeConstraints c(&planning, &a, &b, k, j, std::cos(1.2));
    const int spans = TransferTrajectory::kPositionSpans + k;
    c.grid = detail::sampleGrid(spans, TransferTrajectory::kYawSpans + j, samples);
    if (from_reference && free_knots) {
      // Knots where the reference's rotor forces change: equidistributed 1 + |change| / 2 N per interval.
      std::vector<double> monitor(ref_u.size(), 1.0), breaks(spans + 1, 1.0);
      for (size_t i = 1; i < ref_u.size(); ++i) monitor[i] += (ref_u[i] - ref_u[i - 1]).lpNorm<1>() / 2.0;
      const double total = std::accumulate(monitor.begin(), monitor.end(), 0.0);
      double sum = 0.0;
      breaks[0] = 0.0;
      for (size_t i = 0, q = 1; i < monitor.size() && q < static_cast<size_t>(spans); ++i) {
        while (q < static_cast<size_t>(spans) && sum + monitor[i] >= total * q / spans) {
          breaks[q] = (i + (total * q / spans - sum) / monitor[i]) / monitor.size();
          ++q;
        }
        sum += monitor[i];
      }
      c.span_widths.resize(spans);
      for (int q = 0; q < spans; ++q) c.span_widths[q] = std::max(1e-3, breaks[q + 1] - breaks[q]);
      c.grid = detail::sampleGrid(spans, TransferTrajectory::kYawSpans + j, samples, breaks);
      std::printf("  knots from the reference's force changes at s =");
      for (double x : breaks) std::printf(" %.3f", x);
      std::printf("\n");
    }
    c.prepareBasis();
    std::vector<double> z = shapeVector(thesis.withExtraPoints(k, j), 1.05 * thesis.duration());
    if (from_reference) {
      std::vector<double> at(ref_p.size());  // the samples' normalised times
      for (size_t i = 0; i < at.size(); ++i) at[i] = double(i) / (at.size() - 1);
      z = shapeVector(TransferTrajectory::fitted(a, b, stretch * ref_T, k, j, at, ref_p, ref_yaw, c.span_widths),
                      stretch * ref_T);
      c.build(z.data());
      double e = 0.0, ey = 0.0, snap = 0.0;
      for (size_t i = 0; i < ref_p.size(); ++i) {
        const FlatOutput f = c.trial.evaluateNormalised(at[i]);
        e = std::max(e, (f.position - ref_p[i]).norm());
        ey = std::max(ey, std::abs(f.yaw - ref_yaw[i]));
      }
      for (double t = 0; t < c.trial.duration(); t += 1e-3) snap = std::max(snap, c.trial.evaluate(t).snap.norm());
      std::printf("  start: the reference fitted at %.3f s, dense violation %.3f N, fit error %.4f m %.4f rad, "
                  "max snap %.1f\n", z[0], denseTransferViolation(planning, c.trial, 1e-3).value, e, ey, snap);
    }
    Ipopt::SmartPtr<SplineSpace> nlp = new SplineSpace(&c, z, std::nullopt, exact_hessian);
    Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
    app->Options()->SetIntegerValue("print_level", 0);
    app->Options()->SetStringValue("sb", "yes");
    app->Options()->SetStringValue("hessian_approximation", exact_hessian ? "exact" : "limited-memory");
    app->Options()->SetIntegerValue("max_iter", 1000);
    app->Options()->SetNumericValue("tol", 1e-6);
    app->Initialize();
    const Ipopt::ApplicationReturnStatus status = app->OptimizeTNLP(nlp);
    c.build(nlp->solution().data());
    const Ipopt::SmartPtr<Ipopt::SolveStatistics> stats = app->Statistics();
    std::printf("%7d %7d %9.3f %7.2f %16.3f %d (%d iterations)\n", k, j, c.trial.duration(),
                c.trial.duration() / thesis.duration(), denseTransferViolation(planning, c.trial, 1e-3).value,
                static_cast<int>(status), IsValid(stats) ? stats->IterationCount() : -1);
    std::fflush(stdout);
    if (free_knots) {
      // From that optimum, the knots free as well.
      Ipopt::SmartPtr<SplineSpace> free =
          new SplineSpace(&c, nlp->solution(), SplineSpace::FreeKnots{spans, TransferTrajectory::kYawSpans + j, samples});
      const Ipopt::ApplicationReturnStatus free_status = app->OptimizeTNLP(free);
      c.build(free->solution().data());
      std::printf("%7s %7s %9.3f %7.2f %16.3f %d   free knots: spans at s =", "", "", c.trial.duration(),
                  c.trial.duration() / thesis.duration(), denseTransferViolation(planning, c.trial, 1e-3).value,
                  static_cast<int>(free_status));
      for (int q = 0; q <= spans; ++q) std::printf(" %.3f", c.trial.spanStart(q));
      std::printf("\n");
      c.span_widths.clear();
      c.grid = detail::sampleGrid(spans, TransferTrajectory::kYawSpans + j, samples);
      std::fflush(stdout);
    }
  }
  std::printf("\nT is the sampled optimum from the thesis' shape; a dense violation > 0 means the transfer needs a\n"
              "little more time than T to pass the 1 ms check. ratio: T / the thesis' space's T.\n");
  return 0;
}
