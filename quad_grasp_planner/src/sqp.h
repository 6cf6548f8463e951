// A sequential quadratic programming solver for the transfer shaping (shape_optimisation.cpp): a linear
// objective, many smooth inequality constraints, few variables. Private to the planner core; gtests in
// test_sqp.cpp.
//
// Why not NLopt's SLSQP, which the shaping used first (and still does by default): its subproblem costs
// grow with every constraint row, active or not; with 10 or more extra control points a thousand rows
// (nine per sample) make it 80 % of the planning time, although at most a few dozen are near their limit.
// Here the QP is solved by the dual active-set method of Goldfarb and Idnani, which adds one violated
// constraint at a time: it is solved first over the rows near their limit, and only then is every row
// checked (once, or a few times), so a row far from its limit costs one dot product per check, over its
// nonzeros only (RowRuns).
#pragma once

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

namespace quad_grasp_planner {
namespace detail {

using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using RowMajorRef = Eigen::Ref<const RowMajorMatrix>;  // a matrix or a map of one, without a copy

// The rows of C as runs of nonzero columns: the shaping's rows touch T, the few control points whose
// basis functions are nonzero at their sample and the elastic variable (a quarter of the columns at 24
// points), so the QP's many violation checks (each candidate row once per added constraint) read only
// those. Runs closer than kGap zeros are joined (one short loop is cheaper than two).
class RowRuns {
 public:
  RowRuns() = default;
  explicit RowRuns(const RowMajorRef& C);
  double dot(const RowMajorRef& C, int i, const Eigen::VectorXd& v) const;  // C_i v
  double squaredNorm(const RowMajorRef& C, int i) const;
  // d = J' C_i' (J column-major): each column of J against the row's nonzeros only.
  void transposedProduct(const RowMajorRef& C, const Eigen::MatrixXd& J, int i, Eigen::VectorXd* d) const;

 private:
  std::vector<int> first_, begin_, length_;
};

// What a solve leaves behind (J, R, the active set, C's runs and row norms), from which the same G and C
// are solved again with another b (the SQP's second-order correction) without factoring anew.
struct DualQpFactors {
  bool valid = false;
  Eigen::MatrixXd J, R;
  std::vector<int> active;
  RowRuns rows;
  Eigen::VectorXd inv_norm;
};

// min 1/2 x'Gx + a'x  s.t.  C_i x >= b_i (i < rows of C), G symmetric positive definite.
// `candidates`: the rows to work with first; every row is checked before an answer is returned (empty:
// every row from the start). Returns false when the constraints are inconsistent (or the iteration limit
// is reached); `x` then holds the last iterate. `multipliers` (size rows of C) are >= 0, zero off the
// active set. `hint`: rows to add first, in order, where violated (a warm start: the last active set).
// `factors` (optional): where valid, left by a solve of the same G and C, and the solve starts from them
// (the hint is then not used); they are left valid by a solve that succeeds. `pricing` > 0: each step adds
// the most violated of the `pricing` most violated candidates of the last scan of all candidates, which is
// repeated only when none of those is violated any more (partial pricing: at 24 + 12 points a scan reads
// some 700 rows, and a cold QP takes thousands of steps); 0: the most violated candidate, scanned each step.
// Either way the answer is the QP's minimum; the path to it, and so its rounding, differ.
struct DualQpResult {
  bool solved = false;
  int iterations = 0;  // constraints added or dropped
  int full_checks = 0;
  std::vector<int> active;  // the rows active at the answer, in the order they were added
};
DualQpResult solveDualQp(const Eigen::MatrixXd& G, const Eigen::VectorXd& a, const RowMajorRef& C,
                         const Eigen::VectorXd& b, const std::vector<int>& candidates, Eigen::VectorXd* x,
                         Eigen::VectorXd* multipliers, const std::vector<int>& hint = {},
                         DualQpFactors* factors = nullptr, int pricing = 0);

// min g'z  s.t.  c(z) <= 0, lower <= z <= upper, by SQP: damped BFGS of the Lagrangian's Hessian, the QP
// made always consistent by one elastic variable, and a backtracking line search on the L1 exact penalty.
struct SqpOptions {
  int max_iterations = 150;     // QPs (each after one constraint and Jacobian evaluation)
  double xtol_rel = 1e-7;       // stop when every step component is below this relative to the variable
  double max_time = 1e30;       // wall [s], a backstop
  double screen = 3.0;          // rows with c_i > -screen are the QP's first candidates (units of c)
  double feasibility = 1e-4;    // c_i <= this counts as feasible
  // Converged too when feasible and each of the last stall_window steps gained less than ftol_rel of g'z.
  // The QP's steps are kept within this of the iterate in every variable (units of z), the radius
  // shrinking to what the line search takes and growing where full steps reach it; <= 0: none. Without
  // it, steps along the active constraints (which T does not see) run far and the line search cuts them
  // by 100-500x, 7 evaluations per iteration instead of 4.
  double trust_radius = 1.0;
  int stall_window = 10;
  double ftol_rel = 1e-6;
  // Converged too when feasible (the iterate, and the QP's elastic variable) and the QP's step, the
  // model's best within the trust region, predicts a gain g'd of less than predicted_rel of |g'z|. The
  // shaping's iterates reach that after 20-40 iterations and then creep along the active constraints,
  // each step gaining about as much (radii of millimetres, half the steps cut by the line search), until
  // the stall test ends them tens of iterations later a few tenths of a per cent lower. <= 0: off (an
  // SQP that converges superlinearly passes such a gain within an iteration or two anyway).
  double predicted_rel = 0.0;
  // The QP's partial pricing (solveDualQp's `pricing`).
  int pricing = 32;
};
struct SqpResult {
  std::vector<double> z;        // the last iterate if feasible, else the best feasible one (lowest g'z),
                                // else the last
  bool feasible = false;
  int iterations = 0;
  int evaluations = 0;          // constraint evaluations (with or without the Jacobian)
  std::string status;
  // The last QP's active set, in its rows: constraint i (< m), the elastic variable's (m), the bounds of
  // variable k (m + 1 + 2k lower, m + 2 + 2k upper); a later solve of a like problem may start from it.
  std::vector<int> active;
};
// The SQP's large buffers (the constraint Jacobian twice, the QP's rows: megabytes with many points),
// kept by a caller that solves many problems in turn: they grow to the largest asked and are not
// allocated (and faulted in, page by page) again for every solve.
struct SqpWorkspace {
  std::vector<double> jacobian, jacobian_new, rows;
};
// `constraints(z, c, jacobian)`: c (m) at z; with jacobian != nullptr also dc/dz (row-major m x n, every
// entry written).
// `active_hint`: the first QP's warm start (SqpResult::active of a solve from near z0); else it starts cold.
using SqpConstraints = std::function<void(const double* z, double* c, double* jacobian)>;
SqpResult minimiseLinearSqp(const std::vector<double>& g, int m, const SqpConstraints& constraints,
                            const std::vector<double>& lower, const std::vector<double>& upper,
                            const std::vector<double>& z0, const SqpOptions& options,
                            const std::vector<int>& active_hint = {}, SqpWorkspace* workspace = nullptr);

}  // namespace detail
}  // namespace quad_grasp_planner
