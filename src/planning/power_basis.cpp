#include "planning/power_basis.hpp"

#include "planning/bernstein.hpp"

namespace quadtrack::planning {
namespace {

// k! / (k - r)!, the factor d^r/dτ^r brings down from τ^k (0 when r > k).
double fallingFactorial(int k, int r) {
  if (r > k) return 0.0;
  double value = 1.0;
  for (int i = 0; i < r; ++i) value *= k - i;
  return value;
}

}  // namespace

Eigen::MatrixXd powerToBernstein(int n) {
  Eigen::MatrixXd b = Eigen::MatrixXd::Zero(n + 1, n + 1);
  for (int i = 0; i <= n; ++i) {
    for (int k = 0; k <= i; ++k) b(i, k) = binomial(i, k) / binomial(n, k);
  }
  return b;
}

Eigen::MatrixXd powerDerivative(int n, int r) {
  if (r > n) return Eigen::MatrixXd::Zero(0, n + 1);
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(n - r + 1, n + 1);
  for (int m = 0; m <= n - r; ++m) d(m, m + r) = fallingFactorial(m + r, r);
  return d;
}

Eigen::RowVectorXd powerEndpointDerivative(int n, int r, bool at_end) {
  Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(n + 1);
  if (r > n) return row;
  if (!at_end) {
    row[r] = fallingFactorial(r, r);
    return row;
  }
  for (int k = r; k <= n; ++k) row[k] = fallingFactorial(k, r);
  return row;
}

Eigen::MatrixXd powerDerivativeCost(int n, int r) {
  Eigen::MatrixXd cost = Eigen::MatrixXd::Zero(n + 1, n + 1);
  for (int k = r; k <= n; ++k) {
    for (int l = r; l <= n; ++l) cost(k, l) = fallingFactorial(k, r) * fallingFactorial(l, r) / (k + l - 2 * r + 1);
  }
  return cost;
}

}  // namespace quadtrack::planning
