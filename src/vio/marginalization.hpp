#pragma once
// Marginalization (the prior {r_p, H_p} of eq. 5): when a keyframe leaves the sliding window,
// every residual that involves its state or the landmarks it hosts is linearised at the
// current estimate, its blocks are removed by a Schur complement on the Gauss-Newton system
//   [H_mm H_mr; H_rm H_rr] [δm; δr] = −[b_m; b_r],   H* = H_rr − H_rm H_mm⁺ H_mr,
//   b* = b_r − H_rm H_mm⁺ b_m,
// and the result is kept as a linear residual r_p + J_p (x ⊖ x₀) with J_pᵀJ_p = H*,
// J_pᵀ r_p = b*, on the kept blocks at their linearisation point x₀.

#include <memory>
#include <set>
#include <string>
#include <vector>

#include <ceres/cost_function.h>
#include <ceres/loss_function.h>

#include <Eigen/Core>

namespace quadtrack::vio {

/// One residual term to linearise: a cost, an optional robust loss, its parameter blocks.
struct MarginalizationTerm {
  const ceres::CostFunction* cost = nullptr;
  const ceres::LossFunction* loss = nullptr;  ///< null for a plain squared norm
  std::vector<double*> blocks;
};

/// The linear prior on the kept blocks after a marginalization.
class MarginalizationPrior {
 public:
  /// One kept parameter block: where it lives, whether it is a pose (PoseManifold), and its
  /// value at linearisation.
  struct Block {
    double* address = nullptr;
    int ambient_size = 0;
    int tangent_size = 0;
    bool is_pose = false;
    Eigen::VectorXd linearisation_point;
  };

  /// Linearises `terms` at the blocks' current values and marginalises the blocks in
  /// `marginalised`; blocks in `pose_blocks` are perturbed on PoseManifold. nullptr, with the
  /// reason, when a term fails to evaluate or gives non-finite values, or nothing is kept.
  static std::unique_ptr<MarginalizationPrior> build(const std::vector<MarginalizationTerm>& terms,
                                                     const std::set<const double*>& marginalised,
                                                     const std::set<const double*>& pose_blocks, std::string* error);

  /// The kept blocks, in the order of the prior's parameter blocks.
  const std::vector<Block>& blocks() const { return blocks_; }
  /// The parameter-block addresses, in the order of blocks().
  std::vector<double*> addresses() const;
  /// J_p (rank × Σ tangent sizes) and r_p (rank).
  const Eigen::MatrixXd& jacobian() const { return jacobian_; }
  const Eigen::VectorXd& residual() const { return residual_; }

 private:
  std::vector<Block> blocks_;
  Eigen::MatrixXd jacobian_;
  Eigen::VectorXd residual_;
};

/// The prior as a Ceres cost on its blocks (in MarginalizationPrior::addresses() order).
class MarginalizationFactor final : public ceres::CostFunction {
 public:
  explicit MarginalizationFactor(std::shared_ptr<const MarginalizationPrior> prior);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  std::shared_ptr<const MarginalizationPrior> prior_;
};

}  // namespace quadtrack::vio
