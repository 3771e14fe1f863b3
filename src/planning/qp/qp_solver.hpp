#pragma once
// A primal-dual interior-point method (Mehrotra predictor-corrector) for QpProblem. Each
// Newton step solves the KKT system of kkt_system.hpp: condensed onto the equalities
// (BlockKkt) when the cost and the inequalities separate the variables into small blocks,
// as the Bézier QP's segments, so that a step costs O(M) dense 8 × 8 factorisations;
// otherwise, or when that misses its accuracy, as a whole with Eigen's sparse LDLᵀ on
// the regularised quasi-definite form (AugmentedKkt). Both refine iteratively.

#include <string>

#include <Eigen/Core>

#include "planning/qp/qp_problem.hpp"

namespace quadtrack::planning::qp {

/// Options of QpSolver.
struct QpSolverOptions {
  /// Feasible Bézier QPs converge in at most ~30 iterations; infeasible ones need up to
  /// ~100 for their certificate (see infeasibility_tolerance).
  int max_iterations = 150;
  /// Optimality, relative: the duality gap sᵀz (which bounds how far the cost is above its
  /// optimum) at most tolerance·(1 + |f|), and the dual residual at most tolerance times
  /// the size of the cost's gradient. 1e-7 of a replan's cost (snap + tracking + length)
  /// is far below any difference a trajectory would show; the loop's outcomes are chaotic
  /// in it all the same, and 1e-6 left the target out of view behind paper_obstacles' wall
  /// 0.15 s longer on average over ten seeds, 1e-7 as long as the old 1e-10 residuals.
  double tolerance = 1e-7;
  /// Feasibility, absolute in the caller's units: no row of A x (a control point of the
  /// position in m, of the velocity in m/s, of the acceleration in m/s², a continuity row)
  /// outside its bounds by more than this; a tenth of what TrackingPlanner::verify allows.
  double primal_tolerance = 1e-7;
  /// ε of the Farkas certificate ‖Eᵀy + Gᵀz‖∞ ≤ ε·(-(dᵀy + hᵀz)): feasible points could
  /// only exist at ‖x‖₁ ≥ 1/ε in the equilibrated variables.
  double infeasibility_tolerance = 1e-6;
  double regularization = 1e-11;          ///< δ of the quasi-definite KKT matrix
  /// Largest block of variables (kept apart by P and the inequalities) for which the
  /// condensed BlockKkt factorisation is used on problems too large for DenseKkt; 0 (with
  /// max_dense_variables 0) always uses AugmentedKkt.
  int max_block_size = 32;
  /// Largest number of variables for which the Newton system is factored as one dense
  /// matrix (DenseKkt) instead; 0 never does. Measured on the dumped replan QPs, dense is
  /// 1.7-2x as fast as BlockKkt at 8-24 variables, 1.1-1.4x at 30-38 and slower from 48;
  /// 24 keeps the chains of four and more segments (32 variables) on BlockKkt, whose cost
  /// grows linearly from there.
  int max_dense_variables = 24;

  /// False, with a message naming the option, when a value is out of range.
  bool isValid(std::string* error) const;
};

/// Outcome of a solve.
enum class QpStatus {
  kOptimal,
  kPrimalInfeasible,  ///< no x satisfies l ≤ A x ≤ u (a Farkas certificate was found)
  kDualInfeasible,    ///< the objective is unbounded below on the feasible set
  kIterationLimit,
  kInvalidInput,      ///< see QpProblem::isValid or QpSolverOptions::isValid
  kNumericalError,    ///< the KKT factorisation failed
};

/// Stable lower-case name of a status ("optimal", ...).
const char* toString(QpStatus status);

/// Solution and report of a solve.
struct QpResult {
  QpStatus status = QpStatus::kInvalidInput;
  std::string message;
  Eigen::VectorXd x;               ///< primal solution (meaningful when ok())
  /// Multipliers of the rows of A, Px + q + Aᵀy = 0 (OSQP's sign); when primal infeasible,
  /// the Farkas certificate (Aᵀy ≈ 0 with uᵀy₊ + lᵀy₋ < 0).
  Eigen::VectorXd y;
  double objective = 0.0;
  int iterations = 0;
  double primal_residual = 0.0;    ///< largest violation of the constraints
  double dual_residual = 0.0;      ///< ‖Px + q + Aᵀy‖∞
  double gap = 0.0;                ///< mean complementarity sᵀz / m
  /// Newton-system factorisation used: "dense", "block" or "augmented", with "+augmented"
  /// when the first missed its accuracy and the solve fell back; "refit" when an earlier
  /// certificate proved the problem infeasible (empty if none ran).
  std::string kkt_method;

  bool ok() const { return status == QpStatus::kOptimal; }
};

/// Interior-point QP solver; holds no state between solves.
class QpSolver {
 public:
  explicit QpSolver(QpSolverOptions options = {});
  /// Solves the problem; never throws for bad data (see the status).
  QpResult solve(const QpProblem& problem) const;
  /// The same, first trying `previous_certificate`, the Farkas certificate (QpResult::y)
  /// of an earlier infeasible problem with the same rows: when it still proves this one
  /// infeasible once refitted (farkas_refit.hpp), the result is kPrimalInfeasible after 0
  /// iterations, with kkt_method "refit"; otherwise the problem is solved as above.
  QpResult solve(const QpProblem& problem, const Eigen::VectorXd& previous_certificate) const;

 private:
  /// The interior-point iteration itself, on an already equilibrated problem whose row i
  /// is row_scale[i] times the caller's.
  QpResult solveEquilibrated(const QpProblem& problem, const Eigen::VectorXd& row_scale) const;
  /// solve's body; previous_certificate may be null.
  QpResult solveWithHint(const QpProblem& problem, const Eigen::VectorXd* previous_certificate) const;

  QpSolverOptions options_;
};

}  // namespace quadtrack::planning::qp
