#pragma once
// The Newton system of a small QP (a replan's one to three segments per axis, at most
// QpSolverOptions::max_dense_variables) as one dense matrix: the weak inequality rows
// condensed into
//   H = P + δI + Σ_weak w_i g_i g_iᵀ        (w = (s/z + δ_i)⁻¹, rows a few nonzeros wide)
// and the equalities and the strong rows (the active bounds, see BlockKkt) kept apart in
// the quasi-definite matrix
//   K = [H     Eᵀ    G_sᵀ       ]
//       [E     -δI   0          ]
//       [G_s   0     -(S/Z)_s-δ_i],
// factored by dense LDLᵀ with diagonal pivoting. For a QP this small the sparse
// machinery of BlockKkt (partition, Schur pattern, per-block Woodbury updates) costs
// more than the arithmetic; K is at most a few dozen rows wide. Solves are refined on the
// unregularised system and checked as BlockKkt's are, and report failure the same way.

#include <memory>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/SparseCore>

#include "planning/qp/kkt_system.hpp"
#include "planning/qp/split_constraints.hpp"

namespace quadtrack::planning::qp {

/// Dense factorisation of the Newton system for QPs of few variables.
class DenseKkt final : public KktSystem {
 public:
  /// The system for P_full (both triangles) and the constraints; nullptr when the
  /// problem has more than max_variables variables.
  static std::unique_ptr<DenseKkt> create(const Eigen::SparseMatrix<double>& P_full, const SplitConstraints& constraints,
                                          double delta, Eigen::Index max_variables);

  /// Assembles K for s/z and factors it; raises δ by 10³ up to three times when K's
  /// inertia is not (n, me + strong rows). K is resized when the number of strong rows
  /// changes (a few times per solve near its end).
  bool factorize(const Eigen::VectorXd& s_over_z) override;
  /// Condensed solve plus up to 6 steps of iterative refinement on the unregularised
  /// system; false when a part of the residual stays above 1e-12 of its largest term.
  bool solve(const Eigen::VectorXd& rhs, Eigen::VectorXd* solution) const override;

 private:
  DenseKkt(const Eigen::SparseMatrix<double>& P_full, const SplitConstraints& constraints, double delta);
  bool factorizeWith(double delta);
  void condensedSolve(const Eigen::VectorXd& rhs, Eigen::VectorXd* solution) const;
  bool checkResidual(const Eigen::VectorXd& rhs, const Eigen::VectorXd& solution, Eigen::VectorXd* residual) const;
  // The weight of row `row` of G in H: 0 for a strong row, or none (-1).
  double weakWeight(Eigen::Index row) const;
  // a_uᵀ v for distinct row u.
  double rowDot(std::size_t u, const Eigen::VectorXd& v) const;
  std::size_t distinctOf(Eigen::Index row) const { return distinct_of_[static_cast<std::size_t>(row)]; }

  Eigen::Index n_;
  Eigen::Index me_;
  Eigen::Index mi_;
  double base_delta_;
  Eigen::MatrixXd P_;  // both triangles
  Eigen::MatrixXd E_;
  // G's distinct rows a_u, compressed (entries row_begin_[u] .. row_begin_[u + 1]): the
  // two sides of a ranged row of A are consecutive rows +a and -a of G and share one a.
  struct DistinctRow {
    Eigen::Index upper;  // row of G that is +a_u, or -1
    Eigen::Index lower;  // row of G that is -a_u, or -1
  };
  std::vector<DistinctRow> distinct_;
  std::vector<std::size_t> distinct_of_;  // distinct row of each row of G
  std::vector<Eigen::Index> row_begin_;
  std::vector<Eigen::Index> column_;
  std::vector<double> value_;
  KktNorms norms_;
  double delta_ = 0.0;
  Eigen::VectorXd s_over_z_;
  Eigen::VectorXd weight_;
  std::vector<Eigen::Index> strong_;  // rows of G kept in K, in K's order after E
  Eigen::MatrixXd K_;
  Eigen::LDLT<Eigen::MatrixXd> ldlt_;
  // Work vectors of solve, so that an iteration allocates nothing once they are sized.
  mutable Eigen::VectorXd reduced_, residual_, correction_;
};

}  // namespace quadtrack::planning::qp
