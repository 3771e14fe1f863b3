#pragma once
// The Newton system in its augmented, quasi-definite form
//   [P + δI   Eᵀ    Gᵀ       ]
//   [E        -δI   0        ]
//   [G        0     -S/Z - δI],
// factored by Eigen's sparse LDLᵀ whatever the sparsity. Keeping the inequality block
// (instead of forming P + GᵀWG) avoids the cancellation of huge terms near the solution,
// where s/z of the active bounds tends to 0 and that of the others to infinity; it is the
// accurate fallback of BlockKkt.

#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include "planning/qp/kkt_system.hpp"
#include "planning/qp/split_constraints.hpp"

namespace quadtrack::planning::qp {

/// Sparse LDLᵀ of the whole regularised augmented matrix plus iterative refinement.
class AugmentedKkt final : public KktSystem {
 public:
  /// Assembles and analyses the pattern (ordering, elimination tree) once; P_full holds
  /// both triangles, delta is the base regularisation δ.
  AugmentedKkt(const Eigen::SparseMatrix<double>& P_full, const SplitConstraints& constraints, double delta);

  /// Raises δ by 10³ up to three times when a pivot vanishes (near the end s/z spans
  /// 1e-10..1e16), as regularised interior-point solvers do.
  bool factorize(const Eigen::VectorXd& s_over_z) override;
  /// The regularised factors plus iterative refinement on the unregularised system
  /// (2 steps, 8 after a raise of δ); always meets its target.
  bool solve(const Eigen::VectorXd& rhs, Eigen::VectorXd* solution) const override;

 private:
  Eigen::VectorXd multiply(const Eigen::VectorXd& v) const;

  Eigen::Index n_;
  Eigen::Index me_;
  double base_delta_;
  double delta_;  // the δ of the current factorisation
  Eigen::SparseMatrix<double> K_;
  Eigen::VectorXd diagonal_;  // K's diagonal without δ and the s/z terms
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower> ldlt_;
};

}  // namespace quadtrack::planning::qp
