#pragma once
// The Newton system of one interior-point iteration on E x = d, G x ≤ h (slacks s,
// multipliers y and z ≥ 0):
//   [P  Eᵀ  Gᵀ  ] [dx]   [r_x]
//   [E  0   0   ] [dy] = [r_e]
//   [G  0   -S/Z] [dz]   [r_i],
// factored once per iteration for the current s/z and then solved for the predictor's and
// the corrector's right-hand sides. Three factorisations implement it: AugmentedKkt (any
// sparsity, Eigen's sparse LDLᵀ on the whole matrix), BlockKkt (block-diagonal P and G,
// as the Bézier QP's segments, condensed to the equalities) and DenseKkt (few variables,
// one dense matrix).

#include <algorithm>
#include <initializer_list>

#include <Eigen/Cholesky>
#include <Eigen/Core>

namespace quadtrack::planning::qp {

/// When a factorisation fails (a vanishing pivot, or DenseKkt's wrong inertia), each of
/// them raises the regularisation δ by this factor, at most three times (as regularised
/// interior-point solvers do).
inline constexpr double kDeltaGrowth = 1e3;
inline constexpr double kMaxDeltaGrowth = 1.5e9;

/// Calls factorize_with(δ) for δ = base_delta, then raised by kDeltaGrowth up to
/// kMaxDeltaGrowth·base_delta; true at the first that succeeds.
template <typename FactorizeWith>
bool factorizeRaisingDelta(double base_delta, FactorizeWith factorize_with) {
  for (double delta = base_delta; delta <= base_delta * kMaxDeltaGrowth; delta *= kDeltaGrowth) {
    if (factorize_with(delta)) return true;
  }
  return false;
}

/// Steps of iterative refinement a condensed solve may take to reach kResidualTarget.
inline constexpr int kMaxRefinements = 6;
/// Relative residual a refined solve must reach: ten thousand roundings of the data.
inline constexpr double kResidualTarget = 1e-12;
/// Inequality weights z/s above which the condensed factorisations keep a row out of the
/// condensed matrix: rounding then costs it at most ~1e-16 · 1e6 absolute.
inline constexpr double kStrongWeight = 1e6;
/// δ of the condensed factorisations (BlockKkt, DenseKkt) relative to the solver's, on
/// the primal and the equality blocks (and BlockKkt's Schur floor): their condensed
/// matrices are positive definite whenever every variable is bounded (each control point
/// of a Bézier QP is), so δ only guards the rare singular case, where a failed pivot
/// raises it; at the solver's δ the first solve's O(δ) error needed a refinement step
/// every time.
inline constexpr double kCondensedDeltaRatio = 1e-3;
/// δ of the inequality block relative to the primal δ: far below the s/z of the active
/// bounds it is added to (down to 1e-16), or the refinement would have to undo a
/// relative error > 1.
inline constexpr double kInequalityDeltaRatio = 1e-3;

/// Whether one part (stationarity, equalities or inequalities) of a solve's residual is
/// at most kResidualTarget of the largest term of that part: a backward error, so that
/// neither a huge inequality part hides an inaccurate equality part nor a tiny
/// right-hand side makes the roundings of large cancelling terms look like failure.
template <typename Rhs, typename Residual>
bool residualWithinTarget(const Rhs& rhs_part, const Residual& residual_part, std::initializer_list<double> terms) {
  if (rhs_part.size() == 0) return true;
  const double scale = std::max(rhs_part.cwiseAbs().maxCoeff(), std::max(terms));
  return residual_part.cwiseAbs().maxCoeff() <= kResidualTarget * scale;
}

/// ‖·‖∞ of the blocks of the Newton system, for the backward error of its solves.
struct KktNorms {
  double P = 0.0;   ///< ‖P‖∞
  double E = 0.0;   ///< ‖E‖∞
  double Et = 0.0;  ///< ‖Eᵀ‖∞
  double G = 0.0;   ///< ‖G‖∞
  double Gt = 0.0;  ///< ‖Gᵀ‖∞
};

/// Whether a solve's residual (rhs minus the unregularised matrix times the solution,
/// each stacked as stationarity, n rows; equalities, me; inequalities, the rest) is within
/// kResidualTarget part by part, against the largest term of each part.
inline bool solveWithinTarget(const Eigen::VectorXd& rhs, const Eigen::VectorXd& solution, const Eigen::VectorXd& residual,
                              const Eigen::VectorXd& s_over_z, Eigen::Index n, Eigen::Index me, const KktNorms& norms) {
  const Eigen::Index mi = rhs.size() - n - me;
  auto infNorm = [](const auto& v) { return v.size() == 0 ? 0.0 : v.cwiseAbs().maxCoeff(); };
  const double dx_norm = infNorm(solution.head(n));
  const double dz_norm = infNorm(solution.tail(mi));
  const double D_dz_norm = infNorm(s_over_z.cwiseProduct(solution.tail(mi)));
  return residualWithinTarget(rhs.head(n), residual.head(n),
                              {norms.P * dx_norm, norms.Et * infNorm(solution.segment(n, me)), norms.Gt * dz_norm}) &&
         residualWithinTarget(rhs.segment(n, me), residual.segment(n, me), {norms.E * dx_norm}) &&
         residualWithinTarget(rhs.tail(mi), residual.tail(mi), {norms.G * dx_norm, D_dz_norm});
}

/// Solves A X = B in place with the pivoted LDLᵀ factors of A, whose pivots the caller
/// has checked to be nonzero. (Eigen's LDLT::solveInPlace evaluates into a temporary,
/// an allocation per solve.)
template <typename Derived>
void ldltSolveInPlace(const Eigen::LDLT<Eigen::MatrixXd>& ldlt, Eigen::MatrixBase<Derived>& B) {
  B = ldlt.transpositionsP() * B;
  ldlt.matrixL().solveInPlace(B);
  B = ldlt.vectorD().asDiagonal().inverse() * B;
  ldlt.matrixU().solveInPlace(B);
  B = ldlt.transpositionsP().transpose() * B;
}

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
