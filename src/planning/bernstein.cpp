#include "planning/bernstein.hpp"

#include <cmath>

namespace quadtrack::planning {

double binomial(int n, int k) {
  if (k < 0 || k > n) return 0.0;
  double value = 1.0;
  // Multiplying before dividing keeps every partial product an integer.
  for (int i = 1; i <= std::min(k, n - k); ++i) value = value * (n - std::min(k, n - k) + i) / i;
  return value;
}

Eigen::VectorXd bernsteinBasis(int n, double tau) {
  Eigen::VectorXd basis(n + 1);
  for (int i = 0; i <= n; ++i) basis[i] = binomial(n, i) * std::pow(tau, i) * std::pow(1.0 - tau, n - i);
  return basis;
}

Eigen::MatrixXd derivativeMatrix(int n, int r) {
  if (r > n) return Eigen::MatrixXd::Zero(0, n + 1);
  double factor = 1.0;
  for (int k = 0; k < r; ++k) factor *= n - k;  // n! / (n - r)!
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(n - r + 1, n + 1);
  for (int row = 0; row <= n - r; ++row) {
    // r-th forward difference: Σ_j (-1)^(r - j) C(r, j) c_{row + j}.
    for (int j = 0; j <= r; ++j) d(row, row + j) = factor * ((r - j) % 2 == 0 ? 1.0 : -1.0) * binomial(r, j);
  }
  return d;
}

Eigen::MatrixXd bernsteinGram(int m) {
  Eigen::MatrixXd gram(m + 1, m + 1);
  for (int i = 0; i <= m; ++i) {
    for (int k = 0; k <= m; ++k) gram(i, k) = binomial(m, i) * binomial(m, k) / ((2 * m + 1) * binomial(2 * m, i + k));
  }
  return gram;
}

Eigen::MatrixXd unitDerivativeCost(int n, int r) {
  if (r > n) return Eigen::MatrixXd::Zero(n + 1, n + 1);
  const Eigen::MatrixXd d = derivativeMatrix(n, r);
  return d.transpose() * bernsteinGram(n - r) * d;
}

Eigen::MatrixXd segmentCost(int n, int r, double duration) {
  return std::pow(duration, 1 - 2 * r) * unitDerivativeCost(n, r);
}

}  // namespace quadtrack::planning
