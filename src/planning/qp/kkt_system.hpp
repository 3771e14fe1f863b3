#pragma once
// The Newton system of one interior-point iteration on E x = d, G x ≤ h (slacks s,
// multipliers y and z ≥ 0):
//   [P  Eᵀ  Gᵀ  ] [dx]   [r_x]
//   [E  0   0   ] [dy] = [r_e]
//   [G  0   -S/Z] [dz]   [r_i],
// factored once per iteration for the current s/z and then solved for the predictor's and
// the corrector's right-hand sides. Two factorisations implement it: AugmentedKkt (any
// sparsity, Eigen's sparse LDLᵀ on the whole matrix) and BlockKkt (block-diagonal P and G,
// as the Bézier QP's segments, condensed to the equalities).

#include <Eigen/Core>

namespace quadtrack::planning::qp {

/// When a pivot vanishes, both factorisations raise the regularisation δ by this factor,
/// at most three times (as regularised interior-point solvers do).
inline constexpr double kDeltaGrowth = 1e3;
inline constexpr double kMaxDeltaGrowth = 1.5e9;

/// A factorisation of the Newton system.
class KktSystem {
 public:
  virtual ~KktSystem() = default;
  /// Factors the system for the slack/multiplier ratios s/z; false when it cannot.
  virtual bool factorize(const Eigen::VectorXd& s_over_z) = 0;
  /// Solves for the stacked right-hand side (r_x, r_e, r_i) into (dx, dy, dz); false when
  /// the solution misses its accuracy target (the caller then needs another method).
  virtual bool solve(const Eigen::VectorXd& rhs, Eigen::VectorXd* solution) const = 0;
};

}  // namespace quadtrack::planning::qp
