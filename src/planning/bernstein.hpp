#pragma once
// Bernstein polynomials on [0, 1] (paper eq. 8) and the closed-form matrices the Bézier
// QP is built from: derivative control points, Gram matrices and the cost matrices
// Q^(r) of eq. (12). All exact (rational numbers in double), no numerical integration.

#include <Eigen/Core>

namespace quadtrack::planning {

/// Binomial coefficient C(n, k) as a double (exact for the degrees used here); 0 when k
/// is outside [0, n].
double binomial(int n, int k);

/// The n + 1 Bernstein basis values b_n^i(τ) = C(n, i) τ^i (1 - τ)^(n-i) of eq. (8).
Eigen::VectorXd bernsteinBasis(int n, double tau);

/// (n - r + 1) × (n + 1) matrix mapping the control points of a degree-n curve on [0, 1]
/// to those of its r-th derivative (degree n - r): n!/(n-r)! times the r-th forward
/// difference. Zero rows (an empty matrix) when r > n.
Eigen::MatrixXd derivativeMatrix(int n, int r);

/// Gram matrix G_ik = ∫₀¹ b_m^i b_m^k dτ = C(m,i) C(m,k) / ((2m + 1) C(2m, i + k)).
Eigen::MatrixXd bernsteinGram(int m);

/// ∫₀¹ (d^r/dτ^r b_n(τ)) (d^r/dτ^r b_n(τ))ᵀ dτ: the cost matrix of the r-th derivative on
/// the unit interval, (n + 1) × (n + 1), symmetric positive semidefinite.
Eigen::MatrixXd unitDerivativeCost(int n, int r);

/// Q^(r) of eq. (12) for a segment of this duration when the variables are the position
/// control points p (f(T + τ·duration) = pᵀ b_n(τ)): ∫ (f^(r)(t))² dt = pᵀ Q p with
/// Q = duration^(1 - 2r) · unitDerivativeCost(n, r). (With the paper's scaled points
/// c = p / s the same integral is cᵀ s^(3 - 2r) M c: the scale factor handled exactly.)
Eigen::MatrixXd segmentCost(int n, int r, double duration);

/// Value at τ ∈ [0, 1] of the curve with these control points (one per column), by de
/// Casteljau's algorithm (numerically stable, convex combinations only). A template so that
/// 3-row trajectories keep fixed-size columns.
template <typename Derived>
Eigen::Matrix<double, Derived::RowsAtCompileTime, 1> deCasteljau(const Eigen::MatrixBase<Derived>& control_points,
                                                                 double tau) {
  typename Derived::PlainObject points = control_points;
  for (Eigen::Index level = points.cols() - 1; level > 0; --level) {
    for (Eigen::Index i = 0; i < level; ++i) points.col(i) = (1.0 - tau) * points.col(i) + tau * points.col(i + 1);
  }
  return points.col(0);
}

}  // namespace quadtrack::planning
