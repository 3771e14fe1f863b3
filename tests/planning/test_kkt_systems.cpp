#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <Eigen/Dense>

#include "planning/bezier_qp.hpp"
#include "planning/qp/augmented_kkt.hpp"
#include "planning/qp/block_kkt.hpp"
#include "planning/qp/dense_kkt.hpp"
#include "planning/qp/qp_solver.hpp"
#include "planning/qp/split_constraints.hpp"

namespace quadtrack::planning::qp {
namespace {

using common::AxisBox;

// The x axis QP of three overlapping cubes from rest to rest, with tracking and length
// terms: P and the corridor/limit rows are block-diagonal per segment.
QpProblem chainQp(int segments) {
  BezierQpInput input;
  for (int j = 0; j < segments; ++j) {
    input.boxes.push_back(AxisBox{Eigen::Vector3d(0.8 * j, -0.5, 0.5), Eigen::Vector3d(0.8 * j + 1.0, 0.5, 1.5)});
    input.durations.push_back(0.6 + 0.2 * j);
  }
  input.start_position = input.boxes.front().center();
  input.end_position = input.boxes.back().center();
  input.end_velocity = Eigen::Vector3d::Zero();
  BezierQpOptions options;
  options.weight_tracking = 0.0;
  return buildAxisQp(input, options, 0);
}

// P with both triangles and the split constraints: what the factorisations take.
struct NewtonSystem {
  Eigen::SparseMatrix<double> P_full;
  SplitConstraints c;
};
NewtonSystem newtonSystemOf(const QpProblem& problem) {
  return {problem.P.selfadjointView<Eigen::Upper>(), splitConstraints(problem)};
}

// The unregularised Newton system of kkt_system.hpp as a dense matrix.
Eigen::MatrixXd denseKkt(const Eigen::SparseMatrix<double>& P_full, const SplitConstraints& c, const Eigen::VectorXd& s_over_z) {
  const Eigen::Index n = P_full.rows();
  const Eigen::Index me = c.E.rows();
  const Eigen::Index mi = c.G.rows();
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n + me + mi, n + me + mi);
  K.topLeftCorner(n, n) = Eigen::MatrixXd(P_full);
  K.block(n, 0, me, n) = Eigen::MatrixXd(c.E);
  K.block(0, n, n, me) = Eigen::MatrixXd(c.E).transpose();
  K.block(n + me, 0, mi, n) = Eigen::MatrixXd(c.G);
  K.block(0, n + me, n, mi) = Eigen::MatrixXd(c.G).transpose();
  K.bottomRightCorner(mi, mi).diagonal() = -s_over_z;
  return K;
}

// s/z log-uniform over [10^low, 10^high], as the iteration sees it from start to end.
Eigen::VectorXd spreadRatios(Eigen::Index size, double low, double high, std::mt19937& rng) {
  std::uniform_real_distribution<double> exponent(low, high);
  Eigen::VectorXd ratios(size);
  for (Eigen::Index i = 0; i < size; ++i) ratios[i] = std::pow(10.0, exponent(rng));
  return ratios;
}

TEST(BlockKkt, FindsOneBlockPerSegment) {
  const QpProblem problem = chainQp(5);
  const Eigen::SparseMatrix<double> P_full = problem.P.selfadjointView<Eigen::Upper>();
  const auto kkt = BlockKkt::create(P_full, splitConstraints(problem), 1e-11, 32);
  ASSERT_TRUE(kkt);
  EXPECT_EQ(kkt->blocks(), 5u);
  // A block larger than the limit (8 coefficients per segment) is refused.
  EXPECT_FALSE(BlockKkt::create(P_full, splitConstraints(problem), 1e-11, 7));
}

// With moderate s/z the system is well conditioned: a factorisation must reproduce the
// dense solution to near rounding, as the augmented one does.
void expectTheDenseSolution(KktSystem& kkt, const Eigen::SparseMatrix<double>& P_full, const SplitConstraints& c) {
  std::mt19937 rng(3);
  const Eigen::Index size = P_full.rows() + c.E.rows() + c.G.rows();
  AugmentedKkt augmented(P_full, c, 1e-11);
  const Eigen::VectorXd s_over_z = spreadRatios(c.G.rows(), -2.0, 2.0, rng);
  ASSERT_TRUE(kkt.factorize(s_over_z));
  ASSERT_TRUE(augmented.factorize(s_over_z));
  const Eigen::VectorXd rhs = Eigen::VectorXd::Random(size);
  const Eigen::VectorXd exact = denseKkt(P_full, c, s_over_z).fullPivLu().solve(rhs);
  Eigen::VectorXd from_kkt;
  Eigen::VectorXd from_augmented;
  ASSERT_TRUE(kkt.solve(rhs, &from_kkt));
  ASSERT_TRUE(augmented.solve(rhs, &from_augmented));
  EXPECT_LT((from_kkt - exact).norm(), 1e-9 * exact.norm());
  EXPECT_LT((from_augmented - exact).norm(), 1e-9 * exact.norm());
}

TEST(BlockKkt, MatchesADenseSolveAndTheAugmentedFactorisation) {
  const QpProblem problem = chainQp(3);
  const auto [P_full, c] = newtonSystemOf(problem);
  auto block = BlockKkt::create(P_full, c, 1e-11, 32);
  ASSERT_TRUE(block);
  expectTheDenseSolution(*block, P_full, c);
}

TEST(DenseKkt, MatchesADenseSolveAndTheAugmentedFactorisation) {
  const QpProblem problem = chainQp(3);
  const auto [P_full, c] = newtonSystemOf(problem);
  auto dense = DenseKkt::create(P_full, c, 1e-11, 24);
  ASSERT_TRUE(dense);
  expectTheDenseSolution(*dense, P_full, c);
  // More variables than the limit are refused.
  EXPECT_FALSE(DenseKkt::create(P_full, c, 1e-11, 23));
}

// s/z as near the end of an iteration: a few bounds active (1e-14..1e-8; never both sides
// of a row), the others inactive (1e2..1e8).
Eigen::VectorXd endgameRatios(const SplitConstraints& c, std::mt19937& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Eigen::VectorXd ratios = spreadRatios(c.G.rows(), 2.0, 8.0, rng);
  const Eigen::VectorXd active = spreadRatios(c.G.rows(), -14.0, -8.0, rng);
  for (Eigen::Index k = 0; k < ratios.size(); ++k) {
    const bool pairs_with_previous = k > 0 && c.bound_row[static_cast<std::size_t>(k)] == c.bound_row[static_cast<std::size_t>(k - 1)];
    const bool previous_active = pairs_with_previous && ratios[k - 1] < 1.0;
    if (!previous_active && unit(rng) < 0.1) ratios[k] = active[k];
  }
  return ratios;
}

// Near the end the system is too ill-conditioned to compare solutions. An accepted block
// solve must still be accurate part by part: each block row of the residual (computed
// here densely) is rounding-sized against the largest term of that row, so that the huge
// multipliers of active bounds cannot hide an error in the equalities. Random right-hand
// sides make some of these systems inconsistent enough to be refused (the solver then
// falls back; in the oracle's 230 problems it did on one).
// Returns how many of 20 endgame systems were accepted.
int expectAccurateAcceptedSolves(KktSystem& kkt, const Eigen::SparseMatrix<double>& P_full, const SplitConstraints& c) {
  std::mt19937 rng(5);
  const Eigen::Index n = P_full.rows();
  const Eigen::Index me = c.E.rows();
  const Eigen::Index mi = c.G.rows();
  const Eigen::MatrixXd P = Eigen::MatrixXd(P_full);
  const Eigen::MatrixXd E = Eigen::MatrixXd(c.E);
  const Eigen::MatrixXd G = Eigen::MatrixXd(c.G);
  auto norm = [](const Eigen::MatrixXd& M) { return M.cwiseAbs().rowwise().sum().maxCoeff(); };
  int accepted = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd s_over_z = endgameRatios(c, rng);
    if (!kkt.factorize(s_over_z)) {
      ADD_FAILURE() << "trial " << trial << ": the factorisation failed";
      continue;
    }
    const Eigen::VectorXd rhs = Eigen::VectorXd::Random(n + me + mi);
    Eigen::VectorXd v;
    if (!kkt.solve(rhs, &v)) continue;
    ++accepted;
    const Eigen::VectorXd dx = v.head(n), dy = v.segment(n, me), dz = v.tail(mi);
    const double x_scale = std::max({norm(P) * dx.cwiseAbs().maxCoeff(), norm(E.transpose()) * dy.cwiseAbs().maxCoeff(),
                                     norm(G.transpose()) * dz.cwiseAbs().maxCoeff(), rhs.head(n).cwiseAbs().maxCoeff()});
    const double e_scale = std::max(norm(E) * dx.cwiseAbs().maxCoeff(), rhs.segment(n, me).cwiseAbs().maxCoeff());
    const double i_scale = std::max({norm(G) * dx.cwiseAbs().maxCoeff(), s_over_z.cwiseProduct(dz).cwiseAbs().maxCoeff(),
                                     rhs.tail(mi).cwiseAbs().maxCoeff()});
    EXPECT_LT((P * dx + E.transpose() * dy + G.transpose() * dz - rhs.head(n)).cwiseAbs().maxCoeff(), 1e-10 * x_scale);
    EXPECT_LT((E * dx - rhs.segment(n, me)).cwiseAbs().maxCoeff(), 1e-10 * e_scale);
    EXPECT_LT((G * dx - s_over_z.cwiseProduct(dz) - rhs.tail(mi)).cwiseAbs().maxCoeff(), 1e-10 * i_scale);
  }
  return accepted;
}

TEST(BlockKkt, AcceptedSolvesAreAccuratePartByPart) {
  const QpProblem problem = chainQp(4);
  const auto [P_full, c] = newtonSystemOf(problem);
  auto block = BlockKkt::create(P_full, c, 1e-11, 32);
  ASSERT_TRUE(block);
  // Deterministic (seeded); 12 of these 20 are accepted.
  EXPECT_GE(expectAccurateAcceptedSolves(*block, P_full, c), 8);
}

TEST(DenseKkt, AcceptedSolvesAreAccuratePartByPart) {
  const QpProblem problem = chainQp(3);
  const auto [P_full, c] = newtonSystemOf(problem);
  auto dense = DenseKkt::create(P_full, c, 1e-11, 24);
  ASSERT_TRUE(dense);
  // Deterministic (seeded); 13 of these 20 are accepted.
  EXPECT_GE(expectAccurateAcceptedSolves(*dense, P_full, c), 8);
}

TEST(QpSolver, BlockAndAugmentedFactorisationsGiveTheSameOptimum) {
  const QpProblem problem = chainQp(6);
  const QpResult block = QpSolver().solve(problem);
  QpSolverOptions augmented_only;
  augmented_only.max_block_size = 0;
  const QpResult augmented = QpSolver(augmented_only).solve(problem);
  ASSERT_TRUE(block.ok()) << block.message;
  ASSERT_TRUE(augmented.ok()) << augmented.message;
  EXPECT_EQ(block.kkt_method, "block");
  EXPECT_EQ(augmented.kkt_method, "augmented");
  EXPECT_NEAR(block.objective, augmented.objective, 1e-8 * (1.0 + std::abs(augmented.objective)));
  EXPECT_LT((block.x - augmented.x).cwiseAbs().maxCoeff(), 1e-6 * (1.0 + augmented.x.cwiseAbs().maxCoeff()));
}

// A QP of few variables is factored densely, to the optimum of the other two.
TEST(QpSolver, DenseBlockAndAugmentedFactorisationsGiveTheSameOptimum) {
  const QpProblem problem = chainQp(3);
  const QpResult dense = QpSolver().solve(problem);
  QpSolverOptions block_only;
  block_only.max_dense_variables = 0;
  const QpResult block = QpSolver(block_only).solve(problem);
  QpSolverOptions augmented_only = block_only;
  augmented_only.max_block_size = 0;
  const QpResult augmented = QpSolver(augmented_only).solve(problem);
  ASSERT_TRUE(dense.ok()) << dense.message;
  ASSERT_TRUE(block.ok()) << block.message;
  ASSERT_TRUE(augmented.ok()) << augmented.message;
  EXPECT_EQ(dense.kkt_method, "dense");
  EXPECT_EQ(block.kkt_method, "block");
  // Each cost is within the duality gap, tolerance·(1 + |f|), above the optimum.
  const double tolerance = QpSolverOptions{}.tolerance * (1.0 + std::abs(augmented.objective));
  EXPECT_NEAR(dense.objective, augmented.objective, tolerance);
  EXPECT_NEAR(block.objective, augmented.objective, tolerance);
}

// Rows bounded on one side only (as the band's slacks are), no equalities, and active
// bounds: the dense factorisation's solution is the dense LU's.
TEST(DenseKkt, MatchesADenseSolveWithOneSidedRowsAndNoEqualities) {
  std::mt19937 rng(11);
  std::normal_distribution<double> normal;
  const Eigen::Index n = 6;
  Eigen::MatrixXd root(n, n);
  for (Eigen::Index i = 0; i < root.size(); ++i) root.data()[i] = normal(rng);
  QpProblem problem;
  problem.P = Eigen::MatrixXd((root.transpose() * root).triangularView<Eigen::Upper>()).sparseView();
  problem.q = Eigen::VectorXd::Zero(n);
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(3 * n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    A(i, i) = 1.0;                                   // ranged: l ≤ x_i ≤ u
    A(n + i, i) = 1.0;                               // upper only
    A(2 * n + i, i) = 1.0;                           // lower only, with a neighbour
    A(2 * n + i, (i + 1) % n) = 0.5;
  }
  problem.A = A.sparseView();
  problem.l = Eigen::VectorXd::Constant(3 * n, -1.0);
  problem.u = Eigen::VectorXd::Constant(3 * n, 1.0);
  problem.l.segment(n, n).setConstant(-INFINITY);
  problem.u.tail(n).setConstant(INFINITY);
  const auto [P_full, c] = newtonSystemOf(problem);
  ASSERT_EQ(c.E.rows(), 0);
  ASSERT_EQ(c.G.rows(), 4 * n);
  auto dense = DenseKkt::create(P_full, c, 1e-11, 24);
  ASSERT_TRUE(dense);
  // Two rows near their bounds (strong), the others inside.
  Eigen::VectorXd s_over_z = spreadRatios(c.G.rows(), -1.0, 1.0, rng);
  s_over_z[1] = 1e-10;
  s_over_z[2 * n + 1] = 1e-9;
  ASSERT_TRUE(dense->factorize(s_over_z));
  const Eigen::VectorXd rhs = Eigen::VectorXd::Random(n + c.G.rows());
  const Eigen::VectorXd exact = denseKkt(P_full, c, s_over_z).fullPivLu().solve(rhs);
  Eigen::VectorXd solution;
  ASSERT_TRUE(dense->solve(rhs, &solution));
  EXPECT_LT((solution - exact).norm(), 1e-9 * exact.norm());
  // The limit 0 refuses every problem.
  EXPECT_FALSE(DenseKkt::create(P_full, c, 1e-11, 0));
}

// A dense cost joins every variable: no blocks, the whole system is factored.
TEST(QpSolver, DenseCouplingUsesTheAugmentedFactorisation) {
  std::mt19937 rng(9);
  std::normal_distribution<double> normal;
  const Eigen::Index n = 40;
  Eigen::MatrixXd root(n, n);
  for (Eigen::Index i = 0; i < root.size(); ++i) root.data()[i] = normal(rng);
  const Eigen::MatrixXd P = root.transpose() * root + Eigen::MatrixXd::Identity(n, n);
  QpProblem problem;
  problem.P = Eigen::MatrixXd(P.triangularView<Eigen::Upper>()).sparseView();
  problem.q = Eigen::VectorXd::Random(n) * 10.0;
  problem.A = Eigen::MatrixXd::Identity(n, n).sparseView();
  problem.l = Eigen::VectorXd::Constant(n, -0.1);
  problem.u = Eigen::VectorXd::Constant(n, 0.1);
  const QpResult result = QpSolver().solve(problem);
  ASSERT_TRUE(result.ok()) << result.message;
  EXPECT_EQ(result.kkt_method, "augmented");
}

}  // namespace
}  // namespace quadtrack::planning::qp
