#pragma once
// Ipopt as an independent reference solver (an oracle) for QpProblem, in tests and
// benchmarks only: the QP is handed to Ipopt as a nonlinear program whose Hessian of the
// Lagrangian is the constant P and whose constraint Jacobian is the constant A (its
// single-entry rows as variable bounds), both in sparse triplet form, factorised by MUMPS.

#include <string>

#include <Eigen/Core>

#include "planning/qp/qp_problem.hpp"

namespace quadtrack::test {

/// Options of solveWithIpopt; the defaults are tight enough to judge our solver's 1e-10.
struct IpoptQpOptions {
  double tolerance = 1e-10;  ///< Ipopt `tol`: scaled KKT error at which it stops
  /// Ipopt `constr_viol_tol`: absolute, unscaled row violation; also the absolute
  /// violation and complementarity an acceptable point must meet.
  double constraint_violation_tolerance = 1e-9;
  /// Ipopt `acceptable_tol`: the scaled KKT error at which Ipopt may stop when `tolerance`
  /// stays out of reach for 15 iterations (see IpoptQpStatus).
  double acceptable_tolerance = 1e-6;
  /// Ipopt `bound_relax_factor`. 0 keeps l ≤ Ax ≤ u exact: Ipopt's default 1e-8 widens
  /// every inequality row by 1e-8·max(1, |bound|), which shifts the optimum by the
  /// multipliers times that width and would blur the comparison.
  double bound_relax_factor = 0.0;
  int max_iterations = 500;  ///< Ipopt `max_iter`; the Bézier QPs that converge took at most ~480
  /// Ipopt `max_resto_iter`: successive restoration iterations before giving up. On an
  /// infeasible QP the scaled first run can crawl there for all of max_iterations; the
  /// second opinion (see solveWithIpopt) then decides sooner. At 50 (Ipopt's default
  /// 3000000 is unbounded), 2 of 60 infeasible corridor QPs ended inconclusive in both
  /// runs; at 200 Ipopt declared them infeasible.
  int max_restoration_iterations = 200;
  std::string mu_strategy = "adaptive";  ///< "adaptive" or "monotone"
  int print_level = 0;                   ///< 0..12; 0 prints nothing

  /// False, with a message naming the option, when a value is out of range.
  bool isValid(std::string* error) const;
};

/// What Ipopt concluded. Solved_To_Acceptable_Level counts as kOptimal: with the acceptable
/// tolerances tightened as above (Ipopt's defaults are 1e-2 for violation and
/// complementarity) it means a feasible, complementary point whose stationarity is held
/// at 1e-6 by rounding: the gradient Px + q of these QPs carries an error ε·|P||x| that
/// can exceed what `tolerance` asks. The caller judges the objective (see message).
enum class IpoptQpStatus { kOptimal, kInfeasible, kOther };

/// Stable lower-case name of a status ("optimal", "infeasible", "other").
const char* toString(IpoptQpStatus status);

/// Ipopt's answer for one QP.
struct IpoptQpResult {
  IpoptQpStatus status = IpoptQpStatus::kOther;
  /// Ipopt's ApplicationReturnStatus by name ("Solve_Succeeded", ...; both runs' when it
  /// ran twice), or why it did not run.
  std::string message;
  /// Ipopt's last iterate (the solution when ok()). Rows may be violated by up to ~1e-6
  /// where Ipopt moved bounds of tiny slacks ("slacks too small") near a degenerate optimum.
  Eigen::VectorXd x;
  double objective = 0.0;  ///< ½ xᵀPx + qᵀx at x
  int iterations = 0;      ///< summed over both runs when there were two

  bool ok() const { return status == IpoptQpStatus::kOptimal; }
};

/// Solves min ½ xᵀPx + qᵀx s.t. l ≤ Ax ≤ u (P read from its upper triangle) with Ipopt
/// from x = 0, rerunning with Ipopt's own scaling when the first run is inconclusive;
/// invalid problems or options come back as kOther with the reason.
IpoptQpResult solveWithIpopt(const planning::qp::QpProblem& problem, const IpoptQpOptions& options = {});

}  // namespace quadtrack::test
