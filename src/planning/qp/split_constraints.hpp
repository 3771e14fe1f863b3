#pragma once
// The rows of l ≤ A x ≤ u of a QpProblem split into equalities E x = d and inequalities
// G x ≤ h (an upper bound as +a, a lower bound as -a), the form the interior-point
// iteration works on.

#include <vector>

#include <Eigen/Core>
#include <Eigen/SparseCore>

#include "planning/qp/qp_problem.hpp"

namespace quadtrack::planning::qp {

/// E x = d and G x ≤ h, remembering the row of A each row came from.
struct SplitConstraints {
  Eigen::SparseMatrix<double> E;
  Eigen::VectorXd d;
  Eigen::SparseMatrix<double> G;
  Eigen::VectorXd h;
  std::vector<Eigen::Index> equality_row;  ///< row of A of each equality
  std::vector<Eigen::Index> bound_row;     ///< row of A of each inequality
  std::vector<double> bound_sign;          ///< +1 for an upper bound, -1 for a lower one
};

/// Rows with l = u become equalities; each finite side of the others an inequality.
SplitConstraints splitConstraints(const QpProblem& problem);

}  // namespace quadtrack::planning::qp
