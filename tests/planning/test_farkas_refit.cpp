#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Dense>

#include "planning/bezier_qp.hpp"
#include "planning/qp/farkas_refit.hpp"
#include "planning/qp/qp_solver.hpp"

namespace quadtrack::planning::qp {
namespace {

constexpr double kEpsilon = 1e-6;  // QpSolverOptions::infeasibility_tolerance

// x of an L-shaped corridor's QP (cube 0 spans x in [0, 2], cube 1 x in [1.4, 2]), the UAV at
// x0 moving at v0 (m/s): towards x = 0 at 1.9 m/s it cannot stop inside the corridor at
// 3 m/s² (it needs 1.9²/6 = 0.6 m), at 0.5 m/s it can. Other x0, v0 and durations keep
// the rows of the QP and change its coefficients, as consecutive replans do.
QpProblem xAxisQp(double x0, double v0, double duration_scale) {
  BezierQpInput input;
  input.boxes = {common::AxisBox{Eigen::Vector3d(0, 0, 0.5), Eigen::Vector3d(2, 0.6, 1.5)},
                 common::AxisBox{Eigen::Vector3d(1.4, 0, 0.5), Eigen::Vector3d(2, 3, 1.5)}};
  input.durations = {1.5 * duration_scale, 1.5 * duration_scale};
  input.start_position = Eigen::Vector3d(x0, 0.3, 1.0);
  input.start_velocity = Eigen::Vector3d(v0, 0.0, 0.0);
  input.end_position = Eigen::Vector3d(1.7, 2.5, 1.0);
  input.end_velocity = Eigen::Vector3d::Zero();
  BezierQpOptions options;
  options.weight_tracking = 0.0;
  return buildAxisQp(input, options, 0);
}

// −(uᵀy₊ + lᵀy₋): positive for a certificate.
double margin(const QpProblem& problem, const Eigen::VectorXd& y) {
  double sum = 0.0;
  for (Eigen::Index i = 0; i < y.size(); ++i) {
    if (y[i] != 0.0) sum += (y[i] > 0.0 ? problem.u[i] : problem.l[i]) * y[i];
  }
  return -sum;
}

// The premise of the refit, and what it must deliver: an interior-point certificate of one
// replan proves the next replan's QP infeasible once refitted, with the old signs on a part
// of the old support, and the solver then answers without iterating.
TEST(FarkasRefit, ProvesTheNextReplansQpInfeasibleWithTheLastCertificate) {
  const QpSolver solver;
  const QpResult first = solver.solve(xAxisQp(0.3, -1.9, 1.0));
  ASSERT_EQ(first.status, QpStatus::kPrimalInfeasible);
  ASSERT_GT(first.iterations, 0);
  const QpProblem next = xAxisQp(0.32, -1.85, 1.05);
  ASSERT_EQ(solver.solve(next).status, QpStatus::kPrimalInfeasible);  // the IPM agrees

  Eigen::VectorXd y = first.y;
  ASSERT_TRUE(refitFarkasCertificate(next, kEpsilon, y));
  EXPECT_GT(margin(next, y), 0.0);
  EXPECT_LE((next.A.transpose() * y).cwiseAbs().maxCoeff(), kEpsilon * margin(next, y));
  for (Eigen::Index i = 0; i < y.size(); ++i) {
    if (y[i] == 0.0) continue;
    EXPECT_GT(y[i] * first.y[i], 0.0) << "row " << i;  // the same sign, on the old support
  }
  const QpResult hinted = solver.solve(next, first.y);
  EXPECT_EQ(hinted.status, QpStatus::kPrimalInfeasible);
  EXPECT_EQ(hinted.iterations, 0);
  EXPECT_EQ(hinted.kkt_method, "refit");
  EXPECT_LE((next.A.transpose() * hinted.y).cwiseAbs().maxCoeff(), 1e-9 * margin(next, hinted.y));
}

// The hint may only save time: over starts from hopeless to easy, the solver with the
// last infeasible start's certificate gives exactly the status and solution it gives
// without, and a refit that fails leaves y as it was.
TEST(FarkasRefit, TheHintNeverChangesTheAnswer) {
  const QpSolver solver;
  Eigen::VectorXd certificate = solver.solve(xAxisQp(0.3, -1.9, 1.0)).y;
  int refits = 0;
  int feasible = 0;
  for (double v0 = -1.95; v0 <= 1.0; v0 += 0.05) {
    const QpProblem problem = xAxisQp(0.3, v0, 1.0 + 0.1 * v0);
    const QpResult plain = solver.solve(problem);
    const QpResult hinted = solver.solve(problem, certificate);
    ASSERT_EQ(hinted.status, plain.status) << "v0 " << v0;
    if (plain.ok()) {
      ++feasible;
      EXPECT_EQ(hinted.x, plain.x) << "v0 " << v0;
      Eigen::VectorXd y = certificate;
      EXPECT_FALSE(refitFarkasCertificate(problem, kEpsilon, y));
      EXPECT_EQ(y, certificate);
      continue;
    }
    ASSERT_EQ(plain.status, QpStatus::kPrimalInfeasible);
    refits += hinted.kkt_method == "refit" ? 1 : 0;
    certificate = hinted.y;
  }
  EXPECT_GT(feasible, 10);  // both kinds were met
  EXPECT_GT(refits, 5);
}

TEST(FarkasRefit, RefusesWrongSizesZeroAndInfiniteBounds) {
  // x >= 1 and x <= 0: (−1, +1) is a certificate, its negation leans on the infinite bounds.
  Eigen::MatrixXd A(2, 1);
  A << 1, 1;
  const QpProblem problem{Eigen::MatrixXd::Identity(1, 1).sparseView(), Eigen::VectorXd::Zero(1), A.sparseView(),
                          Eigen::Vector2d(1, -INFINITY), Eigen::Vector2d(INFINITY, 0)};
  Eigen::VectorXd y = Eigen::Vector2d(-2.0, 2.0);
  EXPECT_TRUE(refitFarkasCertificate(problem, kEpsilon, y));
  EXPECT_DOUBLE_EQ(margin(problem, y), 1.0);  // normalised
  y = Eigen::Vector2d(1.0, -1.0);
  EXPECT_FALSE(refitFarkasCertificate(problem, kEpsilon, y));
  y = Eigen::Vector2d::Zero();
  EXPECT_FALSE(refitFarkasCertificate(problem, kEpsilon, y));
  y = Eigen::VectorXd::Constant(3, 1.0);
  EXPECT_FALSE(refitFarkasCertificate(problem, kEpsilon, y));
  y = Eigen::Vector2d(-1.0, NAN);
  EXPECT_FALSE(refitFarkasCertificate(problem, kEpsilon, y));
  // The solver ignores a hint of the wrong size and solves.
  const QpResult solved = QpSolver().solve(problem, Eigen::VectorXd::Ones(5));
  EXPECT_EQ(solved.status, QpStatus::kPrimalInfeasible);
  EXPECT_NE(solved.kkt_method, "refit");
}

}  // namespace
}  // namespace quadtrack::planning::qp
