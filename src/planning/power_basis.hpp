#pragma once
// The power basis of a segment, f(T + τ·d) = Σ_k a_k τ^k, τ ∈ [0, 1]: the variables the
// Bézier QP is solved in. In it the snap cost touches only a_4..a_n (cubics have no snap),
// so a cost of 1e13 (eq. 12 on a 0.05 s segment) never multiplies the world coordinates
// a_0 ≈ several metres: in the Bernstein basis P·p cancels such terms down to rounding
// noise that no solver can converge below. Control points are recovered exactly as
// p = B a with B ≥ 0 (no cancellation).

#include <Eigen/Core>

namespace quadtrack::planning {

/// (n + 1) × (n + 1) lower-triangular B with p = B a: B_ik = C(i, k) / C(n, k) for k ≤ i,
/// the Bernstein control points of the degree-n polynomial with power coefficients a.
Eigen::MatrixXd powerToBernstein(int n);

/// (n - r + 1) × (n + 1) matrix mapping power coefficients a of f to those of its r-th
/// τ-derivative: (d^r/dτ^r f)_m = (m + r)! / m! · a_{m + r}. Empty when r > n.
Eigen::MatrixXd powerDerivative(int n, int r);

/// Row of weights giving d^r f / dτ^r at τ = 0 (at_end false) or τ = 1 from a.
Eigen::RowVectorXd powerEndpointDerivative(int n, int r, bool at_end);

/// ∫₀¹ (d^r/dτ^r τ^k)(d^r/dτ^r τ^l) dτ = k!/(k-r)! · l!/(l-r)! / (k + l - 2r + 1) for
/// k, l ≥ r (0 otherwise): the cost matrix of the r-th derivative in the power basis,
/// exact in closed form. A segment of duration d costs d^(1 - 2r) times this (eq. 12).
Eigen::MatrixXd powerDerivativeCost(int n, int r);

}  // namespace quadtrack::planning
