#pragma once
// The Newton system of a QP whose cost and inequalities keep the variables in small
// independent blocks (the Bézier QP: each segment's coefficients, coupled to their
// neighbours only by the continuity equalities). Eliminating dz and then each block's dx
// leaves the Schur complement of the equalities,
//   S = Σ_b E_b M_b E_bᵀ + δ_S,   M_b = (P_b + δI + G_bᵀ (S/Z)_b⁻¹ G_b)⁻¹,
// which for a chain of segments is block-tridiagonal: a step costs O(M) dense 8 × 8
// factorisations instead of a sparse LDLᵀ of the whole augmented matrix.
// Forming G_bᵀ (S/Z)⁻¹ G_b would mix the weights of active bounds (up to 1e16) with the
// O(1) curvature of the free directions and round the latter away, so rows with weights
// above 1e6 ("strong") are applied through the Woodbury identity instead, with pivoted
// LDLᵀ factors. Every solve is refined on the unregularised system and checked part by
// part; when it misses its accuracy target it reports failure and the caller falls back
// to AugmentedKkt (about 1 % of the oracle's random corridor QPs, at their last steps).

#include <memory>
#include <utility>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>

#include "planning/qp/kkt_system.hpp"
#include "planning/qp/split_constraints.hpp"

namespace quadtrack::planning::qp {

/// Condensed factorisation for block-separable cost and inequalities.
class BlockKkt final : public KktSystem {
 public:
  /// The system for P_full (both triangles) and the constraints, or nullptr when P or an
  /// inequality row joins more than max_block_size variables into one block.
  static std::unique_ptr<BlockKkt> create(const Eigen::SparseMatrix<double>& P_full, const SplitConstraints& constraints,
                                          double delta, Eigen::Index max_block_size);

  /// Dense pivoted LDLᵀ of every block and sparse LDLᵀ of S; raises δ by 10³ up to three
  /// times when a pivot is not positive.
  bool factorize(const Eigen::VectorXd& s_over_z) override;
  /// Condensed solve plus up to 6 steps of iterative refinement on the unregularised
  /// system; false when a part of the residual stays above 1e-12 of its largest term.
  bool solve(const Eigen::VectorXd& rhs, Eigen::VectorXd* solution) const override;

  /// Number of blocks found.
  std::size_t blocks() const { return blocks_.size(); }

 private:
  // One block of variables with its rows of P, G and E as dense matrices.
  struct Block {
    std::vector<Eigen::Index> variables;         // sorted indices into x
    std::vector<Eigen::Index> inequality_rows;   // rows of G inside the block
    std::vector<Eigen::Index> equality_rows;     // sorted rows of E touching the block
    std::vector<Eigen::Index> schur_entries;     // value index in S of each lower (a, b) pair
    Eigen::MatrixXd P;
    Eigen::MatrixXd G;
    Eigen::MatrixXd E;
    std::vector<std::pair<Eigen::Index, Eigen::Index>> distinct_rows;  // (row, its other side or -1)
    Eigen::MatrixXd distinct_G;  // one row of G_b per distinct_rows entry
    Eigen::MatrixXd weighted_G;  // work: distinct_G weighted by its weak rows' weights
    Eigen::MatrixXd H;           // work: H_b before factoring
    Eigen::LDLT<Eigen::MatrixXd> ldlt;  // of H_b
    std::vector<Eigen::Index> strong;   // this iteration's strong rows (into inequality_rows)
    Eigen::MatrixXd G_strong;           // their rows of G_b
    Eigen::MatrixXd U;                  // H_b⁻¹ G_strongᵀ
    Eigen::LDLT<Eigen::MatrixXd> strong_ldlt;  // of C_b = G_strong U + (S/Z)_strong
    // Work arrays of factorize and solve, sized at the first iteration and reused after.
    Eigen::VectorXd strong_d;   // (S/Z) of the strong rows
    Eigen::MatrixXd C;          // C_b before factoring
    Eigen::MatrixXd W;          // L⁻¹ Π E_bᵀ
    Eigen::MatrixXd scaled_W;   // D⁻¹ W
    Eigen::MatrixXd term;       // E_b M_b E_bᵀ
    Eigen::MatrixXd EU;         // E_b U
    Eigen::MatrixXd CinvUE;     // C_b⁻¹ (E_b U)ᵀ
    mutable Eigen::VectorXd f, r_strong, local_dx, local_dz;  // of solveLocal
  };

  BlockKkt(const Eigen::SparseMatrix<double>& P_full, const SplitConstraints& constraints, double delta);
  void analyzeSchurPattern();
  bool factorizeWith(double delta);
  bool factorizeBlock(Block& block, double delta) const;
  const Eigen::MatrixXd& schurTerm(Block& block) const;
  void solveLocal(const Block& block, const Eigen::VectorXd& f, const Eigen::VectorXd& r_strong, Eigen::VectorXd* dx,
                  Eigen::VectorXd* dz_strong) const;
  void condensedSolve(const Eigen::VectorXd& rhs, Eigen::VectorXd* solution) const;
  bool checkResidual(const Eigen::VectorXd& rhs, const Eigen::VectorXd& solution, const Eigen::VectorXd& G_dx,
                     Eigen::VectorXd* residual) const;

  Eigen::SparseMatrix<double> P_;
  Eigen::SparseMatrix<double> E_;
  Eigen::SparseMatrix<double> G_;
  Eigen::Index n_;
  Eigen::Index me_;
  Eigen::Index mi_;
  double base_delta_;
  KktNorms norms_;
  double delta_ = 0.0;          // the δ of the current factorisation
  Eigen::VectorXd s_over_z_;    // of the current factorisation
  Eigen::VectorXd weight_;      // (s/z + δ_i)⁻¹
  Eigen::Array<bool, Eigen::Dynamic, 1> strong_weight_;  // weight_ above kStrongWeight
  std::vector<Block> blocks_;
  Eigen::SparseMatrix<double> S_;  // lower triangle of the Schur complement
  std::vector<Eigen::Index> schur_diagonal_;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower> schur_ldlt_;
  // Work vectors of solve, so that an iteration allocates nothing once they are sized.
  mutable Eigen::VectorXd weak_weighted_, reduced_, dx_, dy_, dz_, G_dx_, schur_rhs_, residual_, correction_, solution_G_dx_;
};

}  // namespace quadtrack::planning::qp
