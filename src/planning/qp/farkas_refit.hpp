#pragma once
// Re-using a proof of infeasibility. Consecutive replans probe nearly the same QP (the
// same rows, coefficients moved by 0.1 s of flight and a rescaled time allocation), and
// the interior-point method needs 15-20 iterations to grow a Farkas certificate for it.
// The last certificate's rows (its support) and signs usually still prove the new QP
// infeasible with other weights. With w_r = σ_r y_r for the support rows r (σ the old
// signs), a certificate is a solution of
//   Σ_r w_r σ_r a_r = 0,   Σ_r w_r σ_r b_r = −1,   w_r ≥ 0 on inequality rows,
// b_r the bound row r leans on (u for σ = +1, l for σ = −1): a sign-constrained
// least-squares problem of a few dozen unknowns, solved by an active-set method started
// from the old weights (Lawson and Hanson's NNLS, without its step that adds rows: the
// support only shrinks). The result is held to the solver's own test of a certificate
// (QpSolver also repeats it in the caller's units), so a refit that no longer proves
// anything is a failed shortcut; like any ε-certificate it cannot tell an infeasible QP
// from one feasible only at very large x (beyond 1/ε).

#include <Eigen/Core>

#include "planning/qp/qp_problem.hpp"

namespace quadtrack::planning::qp {

/// True when y proves l ≤ A x ≤ u empty: ‖Aᵀy‖∞ ≤ ε·(−(uᵀy₊ + lᵀy₋)), no y leaning on an
/// infinite bound.
bool provesInfeasible(const QpProblem& problem, const Eigen::VectorXd& y, double epsilon);

/// Refits `y`, a certificate of an earlier problem with the same rows (OSQP's sign: yᵢ > 0
/// bounds row i from above), to `problem`, keeping the signs of its rows and at most its
/// support. True, with y holding the new certificate, when it proves l ≤ A x ≤ u empty:
/// ‖Aᵀy‖∞ ≤ ε·(−(uᵀy₊ + lᵀy₋)). False (y unchanged) otherwise, and when y has the wrong size.
bool refitFarkasCertificate(const QpProblem& problem, double epsilon, Eigen::VectorXd& y);

}  // namespace quadtrack::planning::qp
