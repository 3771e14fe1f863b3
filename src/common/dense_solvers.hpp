#pragma once
// Eigen's dense decompositions behind plain functions, compiled once in dense_solvers.cpp.
// Each of them (the symmetric eigensolver's tridiagonalisation, the column-pivoting QR)
// costs 5-10 s of compile time in every file that instantiates it, more than most of our
// files take in all; callers of any size pass dynamic matrices (fixed-size arguments convert
// implicitly), and the cost of that copy is nothing next to the decomposition's.

#include <Eigen/Core>

namespace quadtrack::common {

/// The eigen decomposition A = V diag(λ) Vᵀ of a symmetric matrix.
struct SymmetricEigen {
  Eigen::VectorXd values;   ///< λ, ascending
  Eigen::MatrixXd vectors;  ///< V, orthonormal columns in the order of `values`
};

/// The eigen decomposition of the symmetric part ½(A + Aᵀ) of a square matrix.
SymmetricEigen symmetricEigen(const Eigen::MatrixXd& A);

/// The eigenvalues (ascending) of the symmetric part ½(A + Aᵀ) of a square matrix.
Eigen::VectorXd symmetricEigenvalues(const Eigen::MatrixXd& A);

/// x minimising ‖A x − B‖ column by column, by column-pivoting Householder QR (rank-revealing:
/// for a rank-deficient A, the basic solution with the dependent columns' entries zero).
Eigen::MatrixXd solveLeastSquares(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B);

}  // namespace quadtrack::common
