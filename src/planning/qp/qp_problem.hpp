#pragma once
// A convex quadratic program in the OSQP form
//   minimize ½ xᵀ P x + qᵀ x   subject to   l ≤ A x ≤ u,
// with equalities as l = u and one-sided rows as ±infinity: the form the Bézier QP of
// eq. (19) is assembled in, solved by QpSolver and dumped for other solvers.

#include <string>

#include <Eigen/Core>
#include <Eigen/SparseCore>

namespace quadtrack::planning::qp {

/// The problem data; only the upper triangle of P is read (as OSQP does).
struct QpProblem {
  Eigen::SparseMatrix<double> P;  ///< n × n, positive semidefinite
  Eigen::VectorXd q;              ///< n
  Eigen::SparseMatrix<double> A;  ///< m × n
  Eigen::VectorXd l;              ///< m, may hold -infinity
  Eigen::VectorXd u;              ///< m, may hold +infinity

  Eigen::Index variables() const { return q.size(); }
  Eigen::Index constraints() const { return l.size(); }
  /// False, with the reason, for mismatched sizes, NaN or infinite data, or l > u.
  bool isValid(std::string* error) const;
  /// ½ xᵀ P x + qᵀ x with P read from its upper triangle.
  double objective(const Eigen::VectorXd& x) const;
  /// Largest violation of l ≤ A x ≤ u (0 when x is feasible).
  double maxViolation(const Eigen::VectorXd& x) const;
};

}  // namespace quadtrack::planning::qp
