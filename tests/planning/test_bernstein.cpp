#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "planning/bernstein.hpp"
#include "planning/bezier_trajectory.hpp"

namespace quadtrack::planning {
namespace {

// Composite Gauss-Legendre quadrature (5 points on each of `pieces` intervals): exact for
// degree <= 9, and for the degree-20 integrands here (n = 10) its error falls as h^10,
// below 1e-16 with 32 pieces; what remains is the rounding of some 160 terms (~1e-14).
template <typename F>
double integrate(F&& f, double a, double b, int pieces = 32) {
  static const double kNodes[5] = {-0.9061798459386640, -0.5384693101056831, 0.0, 0.5384693101056831,
                                   0.9061798459386640};
  static const double kWeights[5] = {0.2369268850561891, 0.4786286704993665, 0.5688888888888889, 0.4786286704993665,
                                     0.2369268850561891};
  double sum = 0.0;
  const double h = (b - a) / pieces;
  for (int p = 0; p < pieces; ++p) {
    const double mid = a + (p + 0.5) * h;
    for (int k = 0; k < 5; ++k) sum += 0.5 * h * kWeights[k] * f(mid + 0.5 * h * kNodes[k]);
  }
  return sum;
}

// d^r/dτ^r of the basis by central finite differences of the closed-form basis.
Eigen::VectorXd basisDerivativeByDifferences(int n, int r, double tau) {
  if (r == 0) return bernsteinBasis(n, tau);
  const double h = 1e-3;
  return (basisDerivativeByDifferences(n, r - 1, tau + h) - basisDerivativeByDifferences(n, r - 1, tau - h)) / (2 * h);
}

TEST(Bernstein, BinomialsAndPartitionOfUnity) {
  EXPECT_EQ(binomial(7, 0), 1.0);
  EXPECT_EQ(binomial(7, 3), 35.0);
  EXPECT_EQ(binomial(20, 10), 184756.0);
  EXPECT_EQ(binomial(5, 6), 0.0);
  EXPECT_EQ(binomial(5, -1), 0.0);
  for (int n = 1; n <= 10; ++n) {
    for (double tau : {0.0, 0.13, 0.5, 0.91, 1.0}) {
      const Eigen::VectorXd b = bernsteinBasis(n, tau);
      EXPECT_NEAR(b.sum(), 1.0, 1e-14);
      EXPECT_GE(b.minCoeff(), 0.0);
    }
  }
}

TEST(Bernstein, DerivativeMatrixMatchesFiniteDifferences) {
  for (int n = 5; n <= 10; ++n) {
    for (int r = 0; r <= 4; ++r) {
      const Eigen::MatrixXd d = derivativeMatrix(n, r);
      ASSERT_EQ(d.rows(), n - r + 1);
      for (double tau : {0.2, 0.5, 0.77}) {
        // b_n^(r)(τ) = Dᵀ b_{n-r}(τ).
        const Eigen::VectorXd exact = d.transpose() * bernsteinBasis(n - r, tau);
        const Eigen::VectorXd numeric = basisDerivativeByDifferences(n, r, tau);
        // Central differences: error O(h²) times the next derivatives, which grow like n^(r+2).
        EXPECT_LT((exact - numeric).cwiseAbs().maxCoeff(), 1e-4 * std::pow(n, r + 2)) << "n " << n << " r " << r;
      }
    }
  }
  EXPECT_EQ(derivativeMatrix(3, 4).rows(), 0);
}

TEST(Bernstein, CostMatricesMatchQuadrature) {
  for (int n = 5; n <= 10; ++n) {
    const Eigen::MatrixXd gram = bernsteinGram(n);
    for (int i = 0; i <= n; ++i) {
      for (int k = 0; k <= n; ++k) {
        const double numeric = integrate([&](double t) { return bernsteinBasis(n, t)[i] * bernsteinBasis(n, t)[k]; }, 0, 1);
        ASSERT_NEAR(gram(i, k), numeric, 1e-13);
      }
    }
    for (int r = 0; r <= 4; ++r) {
      const Eigen::MatrixXd d = derivativeMatrix(n, r);
      const Eigen::MatrixXd q = unitDerivativeCost(n, r);
      EXPECT_LT((q - q.transpose()).cwiseAbs().maxCoeff(), 1e-9 * q.cwiseAbs().maxCoeff());
      for (int i = 0; i <= n; ++i) {
        for (int k = 0; k <= n; ++k) {
          const double numeric = integrate(
              [&](double t) {
                const Eigen::VectorXd b = d.transpose() * bernsteinBasis(n - r, t);
                return b[i] * b[k];
              },
              0, 1);
          // Entries range over many magnitudes (up to (n!/(n-r)!)²): the rounding of both
          // sides scales with the largest.
          ASSERT_NEAR(q(i, k), numeric, 1e-12 * q.cwiseAbs().maxCoeff()) << "n " << n << " r " << r;
        }
      }
    }
  }
}

// ∫ (f^(r)(t))² dt over a segment of duration d equals pᵀ Q p, with the time scaling exact.
TEST(Bernstein, SegmentCostIntegratesTheScaledDerivative) {
  std::mt19937 rng(4);
  std::normal_distribution<double> normal;
  for (int n : {5, 7, 10}) {
    for (double duration : {0.05, 0.8, 3.0}) {
      Eigen::Matrix<double, 3, Eigen::Dynamic> points(3, n + 1);
      for (Eigen::Index i = 0; i < points.size(); ++i) points.data()[i] = normal(rng);
      const BezierTrajectory trajectory(2.0, {{duration, points}});
      for (int r = 0; r <= 4; ++r) {
        const double numeric =
            integrate([&](double t) { return trajectory.evaluate(t, r).x() * trajectory.evaluate(t, r).x(); }, 2.0,
                      2.0 + duration);
        const Eigen::VectorXd p = points.row(0).transpose();
        const double closed = p.dot(segmentCost(n, r, duration) * p);
        EXPECT_NEAR(closed, numeric, 1e-9 * (1.0 + std::abs(numeric))) << "n " << n << " r " << r << " d " << duration;
      }
    }
  }
}

TEST(BezierTrajectory, EvaluatesSegmentsDerivativesAndEnds) {
  // A straight line at 1 m/s in x made of two segments of degree 3.
  Eigen::Matrix<double, 3, Eigen::Dynamic> first(3, 4);
  first << 0, 1.0 / 3, 2.0 / 3, 1, 0, 0, 0, 0, 1, 1, 1, 1;
  Eigen::Matrix<double, 3, Eigen::Dynamic> second(3, 4);
  second << 1, 2, 3, 4, 0, 0, 0, 0, 1, 1, 1, 1;
  // Assigned, not an initializer list: GCC 12 at -O1 takes the list's copies of dynamic
  // matrices for reads of uninitialised memory (-Wmaybe-uninitialized).
  std::vector<BezierSegment> segments(2);
  segments[0] = {1.0, first};
  segments[1] = {3.0, second};
  const BezierTrajectory line(10.0, segments);
  EXPECT_EQ(line.degree(), 3);
  EXPECT_DOUBLE_EQ(line.endTime(), 14.0);
  EXPECT_TRUE(line.evaluate(10.5).isApprox(Eigen::Vector3d(0.5, 0, 1)));
  EXPECT_TRUE(line.evaluate(12.5).isApprox(Eigen::Vector3d(2.5, 0, 1)));
  EXPECT_TRUE(line.evaluate(12.5, 1).isApprox(Eigen::Vector3d(1, 0, 0)));
  EXPECT_LT(line.evaluate(12.5, 2).norm(), 1e-12);
  EXPECT_TRUE(line.evaluate(99.0).isApprox(Eigen::Vector3d(4, 0, 1)));  // clamped to the end
  EXPECT_TRUE(line.evaluate(-5.0).isApprox(Eigen::Vector3d(0, 0, 1)));  // and to the start
  EXPECT_EQ(line.evaluate(12.0, 9), Eigen::Vector3d::Zero());
  EXPECT_THROW(BezierTrajectory(0.0, {{0.0, first}}), std::invalid_argument);
  EXPECT_THROW(BezierTrajectory(0.0, {{1.0, first}, {1.0, Eigen::Matrix<double, 3, Eigen::Dynamic>::Zero(3, 5)}}),
               std::invalid_argument);
  EXPECT_TRUE(BezierTrajectory().empty());
}

// De Casteljau against the basis sum, and the derivative against finite differences of
// the position, on a random degree-7 curve.
TEST(BezierTrajectory, DerivativesMatchFiniteDifferences) {
  std::mt19937 rng(9);
  std::normal_distribution<double> normal;
  Eigen::Matrix<double, 3, Eigen::Dynamic> points(3, 8);
  for (Eigen::Index i = 0; i < points.size(); ++i) points.data()[i] = normal(rng);
  const BezierTrajectory curve(0.0, {{2.0, points}});
  for (double t : {0.3, 1.1, 1.7}) {
    const Eigen::Vector3d by_basis = points * bernsteinBasis(7, t / 2.0);
    EXPECT_LT((curve.evaluate(t) - by_basis).norm(), 1e-13);
    const double h = 1e-5;
    const Eigen::Vector3d velocity = (curve.evaluate(t + h) - curve.evaluate(t - h)) / (2 * h);
    EXPECT_LT((curve.evaluate(t, 1) - velocity).norm(), 1e-7);
    const Eigen::Vector3d acceleration = (curve.evaluate(t + h, 1) - curve.evaluate(t - h, 1)) / (2 * h);
    EXPECT_LT((curve.evaluate(t, 2) - acceleration).norm(), 1e-6);
  }
}

}  // namespace
}  // namespace quadtrack::planning
