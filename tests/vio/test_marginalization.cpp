#include <gtest/gtest.h>

#include <ceres/problem.h>
#include <ceres/solver.h>

#include <random>

#include "common/rotation.hpp"
#include "vio/marginalization.hpp"
#include "vio/pose_manifold.hpp"

namespace quadtrack::vio {
namespace {

// r = A · [x₁; x₂; …] − c over Euclidean blocks: a linear-Gaussian term.
class LinearTerm final : public ceres::CostFunction {
 public:
  LinearTerm(Eigen::MatrixXd A, Eigen::VectorXd c, std::vector<int> sizes) : A_(std::move(A)), c_(std::move(c)) {
    set_num_residuals(static_cast<int>(c_.size()));
    for (int size : sizes) mutable_parameter_block_sizes()->push_back(size);
  }
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    Eigen::Map<Eigen::VectorXd> r(residuals, num_residuals());
    r = -c_;
    int column = 0;
    for (std::size_t k = 0; k < parameter_block_sizes().size(); ++k) {
      const int size = parameter_block_sizes()[k];
      r += A_.middleCols(column, size) * Eigen::Map<const Eigen::VectorXd>(parameters[k], size);
      if (jacobians != nullptr && jacobians[k] != nullptr) {
        Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> J(jacobians[k], num_residuals(), size);
        J = A_.middleCols(column, size);
      }
      column += size;
    }
    return true;
  }

 private:
  Eigen::MatrixXd A_;
  Eigen::VectorXd c_;
};

std::unique_ptr<LinearTerm> randomTerm(std::mt19937& rng, int rows, std::vector<int> sizes) {
  std::normal_distribution<double> unit;
  int columns = 0;
  for (int size : sizes) columns += size;
  Eigen::MatrixXd A(rows, columns);
  Eigen::VectorXd c(rows);
  for (int i = 0; i < rows; ++i) {
    c[i] = unit(rng);
    for (int j = 0; j < columns; ++j) A(i, j) = unit(rng);
  }
  return std::make_unique<LinearTerm>(A, c, sizes);
}

void solve(ceres::Problem* problem) {
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.function_tolerance = 1e-16;
  options.gradient_tolerance = 1e-16;
  options.parameter_tolerance = 1e-16;
  ceres::Solver::Summary summary;
  ceres::Solve(options, problem, &summary);
  ASSERT_TRUE(summary.IsSolutionUsable()) << summary.BriefReport();
}

// For a linear-Gaussian problem, marginalising x and solving the rest with the prior gives
// exactly the full problem's solution for y and z: the Schur complement loses nothing.
TEST(Marginalization, PriorOfALinearProblemReproducesTheFullSolution) {
  std::mt19937 rng(5);
  const auto t_xy = randomTerm(rng, 4, {3, 3});
  const auto t_x = randomTerm(rng, 2, {3});
  const auto t_yz = randomTerm(rng, 4, {3, 3});
  const auto t_z = randomTerm(rng, 2, {3});
  ceres::Problem::Options no_ownership;
  no_ownership.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;

  double x[3] = {0, 0, 0}, y[3] = {0, 0, 0}, z[3] = {0, 0, 0};
  ceres::Problem full(no_ownership);
  full.AddResidualBlock(t_xy.get(), nullptr, x, y);
  full.AddResidualBlock(t_x.get(), nullptr, x);
  full.AddResidualBlock(t_yz.get(), nullptr, y, z);
  full.AddResidualBlock(t_z.get(), nullptr, z);
  solve(&full);
  const Eigen::Vector3d y_full(y), z_full(z);

  double x2[3] = {0.3, -0.2, 0.1}, y2[3] = {0.5, 0.4, -0.3}, z2[3] = {0, 0, 0};
  std::string error;
  const std::shared_ptr<const MarginalizationPrior> prior = MarginalizationPrior::build(
      {{t_xy.get(), nullptr, {x2, y2}}, {t_x.get(), nullptr, {x2}}}, {x2}, {}, &error);
  ASSERT_NE(prior, nullptr) << error;
  ASSERT_EQ(prior->blocks().size(), 1u);
  EXPECT_EQ(prior->blocks()[0].address, y2);
  MarginalizationFactor prior_factor(prior);
  ceres::Problem reduced(no_ownership);
  reduced.AddResidualBlock(&prior_factor, nullptr, prior->addresses());
  reduced.AddResidualBlock(t_yz.get(), nullptr, y2, z2);
  reduced.AddResidualBlock(t_z.get(), nullptr, z2);
  solve(&reduced);
  EXPECT_LT((Eigen::Vector3d(y2) - y_full).norm(), 1e-9);
  EXPECT_LT((Eigen::Vector3d(z2) - z_full).norm(), 1e-9);
}

// On a pose block the prior is linear in the tangent: at x₀ ⊕ δ it is r_p + J_p δ exactly,
// and its ambient Jacobian times PlusJacobian is J_p.
TEST(Marginalization, PriorOnAPoseIsLinearInTheTangentOfItsLinearisationPoint) {
  std::mt19937 rng(9);
  double pose[kPoseSize];
  Eigen::Map<Eigen::Vector3d>(pose) << 1.0, -2.0, 0.5;
  Eigen::Map<Eigen::Quaterniond>(pose + 3) = common::expQuaternion(Eigen::Vector3d(0.4, -0.3, 1.2));
  double other[3] = {0.1, 0.2, 0.3};
  // A term on [pose (7 ambient), other (3)] whose ambient Jacobian reaches the quaternion.
  const auto term = randomTerm(rng, 9, {kPoseSize, 3});
  std::string error;
  const std::shared_ptr<const MarginalizationPrior> prior =
      MarginalizationPrior::build({{term.get(), nullptr, {pose, other}}}, {other}, {pose}, &error);
  ASSERT_NE(prior, nullptr) << error;
  ASSERT_EQ(prior->blocks().size(), 1u);
  EXPECT_TRUE(prior->blocks()[0].is_pose);
  EXPECT_EQ(prior->jacobian().cols(), kPoseTangentSize);

  const MarginalizationFactor factor(prior);
  Eigen::Matrix<double, kPoseTangentSize, 1> delta;
  delta << 0.05, -0.02, 0.03, 0.2, -0.1, 0.15;
  double moved[kPoseSize];
  PoseManifold().Plus(pose, delta.data(), moved);
  const double* parameters[] = {moved};
  Eigen::VectorXd r(factor.num_residuals());
  Eigen::Matrix<double, Eigen::Dynamic, kPoseSize, Eigen::RowMajor> ambient(factor.num_residuals(), kPoseSize);
  double* jacobians[] = {ambient.data()};
  ASSERT_TRUE(factor.Evaluate(parameters, r.data(), jacobians));
  EXPECT_LT((r - (prior->residual() + prior->jacobian() * delta)).norm(), 1e-12);
  const double* at_linearisation[] = {pose};
  ASSERT_TRUE(factor.Evaluate(at_linearisation, r.data(), jacobians));
  EXPECT_TRUE((ambient * posePlusJacobian(pose)).isApprox(prior->jacobian(), 1e-12));
}

TEST(Marginalization, RefusesToKeepNothing) {
  std::mt19937 rng(1);
  const auto term = randomTerm(rng, 2, {3});
  double x[3] = {0, 0, 0};
  std::string error;
  EXPECT_EQ(MarginalizationPrior::build({{term.get(), nullptr, {x}}}, {x}, {}, &error), nullptr);
  EXPECT_NE(error.find("keeps no parameter block"), std::string::npos);
}

}  // namespace
}  // namespace quadtrack::vio
