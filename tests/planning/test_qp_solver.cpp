#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <Eigen/Dense>

#include "planning/qp/qp_solver.hpp"

namespace quadtrack::planning::qp {
namespace {

Eigen::SparseMatrix<double> sparse(const Eigen::MatrixXd& dense) { return dense.sparseView(); }

// Upper triangle, as the problem stores P.
Eigen::SparseMatrix<double> upper(const Eigen::MatrixXd& dense) {
  return Eigen::MatrixXd(dense.triangularView<Eigen::Upper>()).sparseView();
}

// The KKT conditions, which for a convex QP certify optimality: stationarity, primal
// feasibility, and complementarity with the sign of each multiplier.
void expectKkt(const QpProblem& problem, const QpResult& result, double tolerance) {
  ASSERT_TRUE(result.ok()) << toString(result.status) << " " << result.message;
  const Eigen::VectorXd x = result.x;
  const Eigen::VectorXd ax = problem.A * x;
  const Eigen::VectorXd stationarity =
      Eigen::VectorXd(problem.P.selfadjointView<Eigen::Upper>() * x) + problem.q + problem.A.transpose() * result.y;
  EXPECT_LT(stationarity.cwiseAbs().maxCoeff(), tolerance * (1.0 + problem.q.cwiseAbs().maxCoeff()));
  EXPECT_LT(problem.maxViolation(x), tolerance);
  // The solver drives the duality gap to tolerance relative to the objective; each
  // product multiplier × slack is a part of it.
  const double complementarity = tolerance * (1.0 + std::abs(result.objective));
  for (Eigen::Index i = 0; i < ax.size(); ++i) {
    // A positive multiplier belongs to an active upper bound, a negative one to a lower.
    const double y = result.y[i];
    if (y > 0.0) {
      ASSERT_TRUE(std::isfinite(problem.u[i]) || y < tolerance) << "row " << i;
      if (std::isfinite(problem.u[i])) {
        EXPECT_LT(y * (problem.u[i] - ax[i]), complementarity) << "row " << i;
      }
    }
    if (y < 0.0) {
      ASSERT_TRUE(std::isfinite(problem.l[i]) || -y < tolerance) << "row " << i;
      if (std::isfinite(problem.l[i])) {
        EXPECT_LT(-y * (ax[i] - problem.l[i]), complementarity) << "row " << i;
      }
    }
  }
}

TEST(QpSolver, UnconstrainedAndEqualityConstrained) {
  Eigen::MatrixXd P(2, 2);
  P << 4, 1, 1, 2;
  QpProblem problem{upper(P), Eigen::Vector2d(1, 1), Eigen::SparseMatrix<double>(0, 2), Eigen::VectorXd(0),
                    Eigen::VectorXd(0)};
  const QpResult free = QpSolver().solve(problem);
  ASSERT_TRUE(free.ok());
  EXPECT_LT((free.x - P.ldlt().solve(-problem.q)).norm(), 1e-10);

  // With x0 + x1 = 1 (and the same row twice: rank-deficient equalities are handled).
  Eigen::MatrixXd A(2, 2);
  A << 1, 1, 1, 1;
  problem.A = sparse(A);
  problem.l = Eigen::Vector2d(1, 1);
  problem.u = Eigen::Vector2d(1, 1);
  const QpResult constrained = QpSolver().solve(problem);
  Eigen::Matrix3d kkt;
  kkt << 4, 1, 1, 1, 2, 1, 1, 1, 0;
  const Eigen::Vector3d exact = kkt.lu().solve(Eigen::Vector3d(-1, -1, 1));
  ASSERT_TRUE(constrained.ok()) << constrained.message;
  EXPECT_LT((constrained.x - exact.head<2>()).norm(), 1e-9);
  EXPECT_NEAR(constrained.objective, problem.objective(exact.head<2>()), 1e-12);
}

// Random strictly convex and merely convex QPs with bounds, ranges and equalities.
TEST(QpSolver, RandomProblemsMeetTheKktConditions) {
  std::mt19937 rng(17);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int active = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 2 + trial % 25;
    const int m = trial % 30;
    Eigen::MatrixXd R(n, n);
    for (Eigen::Index i = 0; i < R.size(); ++i) R.data()[i] = normal(rng);
    // Every third problem has a singular P (semidefinite), bounded by box rows below.
    const int rank = trial % 3 == 0 ? n / 2 : n;
    const Eigen::MatrixXd P = R.leftCols(rank) * R.leftCols(rank).transpose();
    Eigen::VectorXd q(n);
    for (int i = 0; i < n; ++i) q[i] = 3.0 * normal(rng);
    Eigen::MatrixXd A(m + n, n);
    Eigen::VectorXd l(m + n);
    Eigen::VectorXd u(m + n);
    const Eigen::VectorXd feasible = Eigen::VectorXd::NullaryExpr(n, [&] { return normal(rng); });
    for (int i = 0; i < m; ++i) {
      for (int k = 0; k < n; ++k) A(i, k) = normal(rng);
      const double at = A.row(i).dot(feasible);
      const double kind = unit(rng);
      l[i] = kind < 0.2 ? at : (kind < 0.6 ? at - unit(rng) : -INFINITY);
      u[i] = kind < 0.2 ? at : (kind < 0.6 ? INFINITY : at + unit(rng));
    }
    A.bottomRows(n).setIdentity();  // a box keeps the semidefinite ones bounded
    l.tail(n) = feasible.array() - 2.0;
    u.tail(n) = feasible.array() + 2.0;
    const QpProblem problem{upper(P), q, sparse(A), l, u};
    // The iteration's own accuracy, at a tolerance far below the planner's default.
    QpSolverOptions tight;
    tight.tolerance = 1e-9;
    const QpResult result = QpSolver(tight).solve(problem);
    expectKkt(problem, result, 1e-7);
    active += (result.y.cwiseAbs().array() > 1e-6).count() > 0 ? 1 : 0;
    EXPECT_LE(result.iterations, 40) << "trial " << trial;
  }
  EXPECT_GT(active, 200);  // most problems end with active constraints: the test bites
}

TEST(QpSolver, DetectsInfeasibleAndUnboundedProblems) {
  // x >= 1 and x <= 0.
  Eigen::MatrixXd A(2, 1);
  A << 1, 1;
  const QpProblem infeasible{upper(Eigen::MatrixXd::Identity(1, 1)), Eigen::VectorXd::Zero(1), sparse(A),
                             Eigen::Vector2d(1, -INFINITY), Eigen::Vector2d(INFINITY, 0)};
  EXPECT_EQ(QpSolver().solve(infeasible).status, QpStatus::kPrimalInfeasible);
  // Two contradictory equalities on x0 + x1.
  Eigen::MatrixXd B(2, 2);
  B << 1, 1, 1, 1;
  const QpProblem contradictory{upper(Eigen::MatrixXd::Identity(2, 2)), Eigen::VectorXd::Zero(2), sparse(B),
                                Eigen::Vector2d(1, 2), Eigen::Vector2d(1, 2)};
  EXPECT_EQ(QpSolver().solve(contradictory).status, QpStatus::kPrimalInfeasible);
  // minimise -x subject to x >= 0.
  const QpProblem unbounded{Eigen::SparseMatrix<double>(1, 1), -Eigen::VectorXd::Ones(1), sparse(Eigen::MatrixXd::Ones(1, 1)),
                            Eigen::VectorXd::Zero(1), Eigen::VectorXd::Constant(1, INFINITY)};
  EXPECT_EQ(QpSolver().solve(unbounded).status, QpStatus::kDualInfeasible);
}

TEST(QpSolver, RejectsInvalidInput) {
  const QpProblem good{upper(Eigen::MatrixXd::Identity(2, 2)), Eigen::VectorXd::Zero(2),
                       sparse(Eigen::MatrixXd::Ones(1, 2)), Eigen::VectorXd::Zero(1), Eigen::VectorXd::Ones(1)};
  ASSERT_TRUE(QpSolver().solve(good).ok());
  QpProblem nan_q = good;
  nan_q.q[0] = NAN;
  QpProblem crossed = good;
  crossed.l[0] = 2.0;
  QpProblem short_bounds = good;
  short_bounds.u = Eigen::VectorXd::Ones(2);
  QpProblem wrong_p = good;
  wrong_p.P = upper(Eigen::MatrixXd::Identity(3, 3));
  QpProblem nan_bound = good;
  nan_bound.u[0] = NAN;
  for (const QpProblem* bad : {&nan_q, &crossed, &short_bounds, &wrong_p, &nan_bound}) {
    const QpResult result = QpSolver().solve(*bad);
    EXPECT_EQ(result.status, QpStatus::kInvalidInput);
    EXPECT_FALSE(result.message.empty());
  }
  QpSolverOptions options;
  options.tolerance = 0.0;
  EXPECT_EQ(QpSolver(options).solve(good).status, QpStatus::kInvalidInput);
  options = QpSolverOptions{};
  options.max_block_size = -1;
  const QpResult negative_block = QpSolver(options).solve(good);
  EXPECT_EQ(negative_block.status, QpStatus::kInvalidInput);
  EXPECT_NE(negative_block.message.find("max_block_size"), std::string::npos);
  options = QpSolverOptions{};
  options.max_iterations = 1;
  EXPECT_EQ(QpSolver(options).solve(good).status, QpStatus::kIterationLimit);
}

}  // namespace
}  // namespace quadtrack::planning::qp
