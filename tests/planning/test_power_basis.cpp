// The power basis of a segment (power_basis.hpp) against the Bernstein machinery it stands
// in for: the same curve, derivatives, endpoint values and cost integrals.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <Eigen/LU>

#include "planning/bernstein.hpp"
#include "planning/power_basis.hpp"

namespace quadtrack::planning {
namespace {

// Σ_k a_k τ^k by Horner's rule.
double powerValue(const Eigen::VectorXd& a, double tau) {
  double value = 0.0;
  for (Eigen::Index k = a.size() - 1; k >= 0; --k) value = value * tau + a[k];
  return value;
}

Eigen::VectorXd randomCoefficients(std::mt19937& rng, int n) {
  std::normal_distribution<double> normal;
  Eigen::VectorXd a(n + 1);
  for (Eigen::Index k = 0; k <= n; ++k) a[k] = normal(rng);
  return a;
}

TEST(PowerBasis, BernsteinPointsDescribeTheSameCurve) {
  std::mt19937 rng(11);
  for (int n : {3, 5, 7, 10}) {
    const Eigen::VectorXd a = randomCoefficients(rng, n);
    const Eigen::VectorXd p = powerToBernstein(n) * a;
    for (double tau : {0.0, 0.13, 0.5, 0.77, 1.0}) {
      // Both evaluations are sums of O(1) terms: agreement to rounding.
      EXPECT_NEAR(deCasteljau(p.transpose(), tau)[0], powerValue(a, tau), 1e-13 * 64) << "n " << n << " tau " << tau;
    }
  }
}

TEST(PowerBasis, DerivativesAndEndpointsMatchTheBernsteinForm) {
  std::mt19937 rng(12);
  for (int n : {5, 7}) {
    const Eigen::VectorXd a = randomCoefficients(rng, n);
    const Eigen::VectorXd p = powerToBernstein(n) * a;
    for (int r = 0; r <= 4; ++r) {
      // Control points of the r-th derivative two ways: differences of p, or B of the
      // derivative's power coefficients.
      const Eigen::VectorXd by_differences = derivativeMatrix(n, r) * p;
      const Eigen::VectorXd by_power = powerToBernstein(n - r) * (powerDerivative(n, r) * a);
      EXPECT_LT((by_differences - by_power).cwiseAbs().maxCoeff(), 1e-12 * by_differences.cwiseAbs().maxCoeff())
          << "n " << n << " r " << r;
      // The first and last of them are the derivative at τ = 0 and τ = 1.
      EXPECT_NEAR(powerEndpointDerivative(n, r, false).dot(a), by_differences[0], 1e-10 * (1.0 + std::abs(by_differences[0])));
      EXPECT_NEAR(powerEndpointDerivative(n, r, true).dot(a), by_differences[n - r],
                  1e-10 * (1.0 + std::abs(by_differences[n - r])));
    }
  }
  EXPECT_EQ(powerDerivative(3, 4).rows(), 0);
}

TEST(PowerBasis, CostMatrixIsTheBernsteinCostInTheOtherBasis) {
  // aᵀ M(r) a = pᵀ U(r) p with p = B a: the same integral ∫₀¹ (f^(r))² dτ.
  for (int n : {5, 7, 10}) {
    const Eigen::MatrixXd B = powerToBernstein(n);
    for (int r = 0; r <= 4; ++r) {
      const Eigen::MatrixXd transformed = B.transpose() * unitDerivativeCost(n, r) * B;
      const Eigen::MatrixXd direct = powerDerivativeCost(n, r);
      EXPECT_LT((transformed - direct).cwiseAbs().maxCoeff(), 1e-11 * direct.cwiseAbs().maxCoeff()) << "n " << n << " r " << r;
    }
  }
}

TEST(PowerBasis, SnapCostIgnoresTheCubicPartExactly) {
  // The reason for the basis: the snap cost has exact zeros on a_0..a_3, so world
  // positions (a_0 of several metres) never meet its large entries.
  const Eigen::MatrixXd snap = powerDerivativeCost(7, 4);
  EXPECT_EQ(snap.topRows(4).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(snap.leftCols(4).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_GT(Eigen::Matrix4d(snap.bottomRightCorner(4, 4)).determinant(), 0.0);
}

}  // namespace
}  // namespace quadtrack::planning
