#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <ceres/manifold_test_utils.h>

#include <random>

#include "common/rotation.hpp"
#include "vio/imu_factor.hpp"
#include "vio/pose_manifold.hpp"

namespace quadtrack::vio {
namespace {

using Eigen::Vector3d;
using Vector = Eigen::VectorXd;

Vector randomPose(std::mt19937& rng) {
  std::normal_distribution<double> unit;
  Vector pose(kPoseSize);
  pose << unit(rng), unit(rng), unit(rng), Eigen::Quaterniond::UnitRandom().coeffs();
  return pose;
}

TEST(PoseManifold, SatisfiesTheManifoldInvariants) {
  std::srand(3);  // Eigen's UnitRandom draws from std::rand
  std::mt19937 rng(3);
  std::normal_distribution<double> unit;
  const PoseManifold manifold;
  for (int trial = 0; trial < 10; ++trial) {
    const Vector x = randomPose(rng);
    Vector y = randomPose(rng);
    // q and −q are one rotation, and Plus returns the one nearer to x: compare in x's hemisphere.
    if (x.tail<4>().dot(y.tail<4>()) < 0.0) y.tail<4>() *= -1.0;
    Vector delta(kPoseTangentSize);
    for (int k = 0; k < kPoseTangentSize; ++k) delta[k] = 0.5 * unit(rng);
    using namespace ceres;  // the macro names Ceres's matchers unqualified
    EXPECT_THAT_MANIFOLD_INVARIANTS_HOLD(manifold, x, delta, y, 1e-9);
  }
}

TEST(PoseManifold, PerturbsTheRotationOnTheRight) {
  Vector x(kPoseSize);
  const Eigen::Quaterniond q = common::expQuaternion(Vector3d(0.3, -0.2, 0.5));
  x << 1.0, 2.0, 3.0, q.coeffs();
  Vector delta(kPoseTangentSize);
  delta << 0.1, 0.2, 0.3, 0.0, 0.0, 0.25;
  Vector y(kPoseSize);
  PoseManifold().Plus(x.data(), delta.data(), y.data());
  EXPECT_TRUE(posePosition(y.data()).isApprox(Vector3d(1.1, 2.2, 3.3), 1e-15));
  const Eigen::Quaterniond expected = q * common::expQuaternion(Vector3d(0.0, 0.0, 0.25));
  EXPECT_NEAR(poseRotation(y.data()).angularDistance(expected), 0.0, 1e-12);
}

// A preintegration of a rotating, accelerating IMU over 0.3 s, and two states near the ones
// it implies, with biases away from the linearisation point.
struct ImuFactorFixture {
  ImuFactorFixture() : preintegration(sample(0), ImuBias{}, ImuNoise{}) {
    for (int k = 1; k <= 60; ++k) preintegration.add(sample(k));
    std::mt19937 rng(11);
    std::normal_distribution<double> unit;
    const auto random3 = [&](double sigma) -> Vector3d { return Vector3d(unit(rng), unit(rng), unit(rng)) * sigma; };
    NavState i, j;
    i.p_world_body = random3(1.0);
    i.q_world_body = common::expQuaternion(random3(1.0));
    i.v_world = random3(1.0);
    i.bias.gyroscope = random3(0.01);
    i.bias.accelerometer = random3(0.1);
    j.p_world_body = random3(1.0);
    j.q_world_body = common::expQuaternion(random3(1.0));
    j.v_world = random3(1.0);
    j.bias.gyroscope = random3(0.01);
    j.bias.accelerometer = random3(0.1);
    navStateToBlocks(i, pose_i, speed_bias_i);
    navStateToBlocks(j, pose_j, speed_bias_j);
  }
  static common::ImuSample sample(int k) {
    const double t = 0.005 * k;
    common::ImuSample s;
    s.t_ns = 5'000'000LL * k;
    s.gyro_imu = Vector3d(0.5 * std::sin(3 * t), 0.8, -0.4 * std::cos(2 * t));
    s.accel_imu = Vector3d(1.0 + std::cos(4 * t), -0.5, 9.81 + std::sin(5 * t));
    return s;
  }
  ImuPreintegration preintegration;
  double pose_i[kPoseSize], speed_bias_i[kSpeedBiasSize], pose_j[kPoseSize], speed_bias_j[kSpeedBiasSize];
};

// The analytic tangent Jacobians of eq. (6) against central differences through the
// manifold's Plus (error O(h²) with h = 1e-6, against Jacobian entries of order 1).
TEST(ImuFactor, AnalyticJacobiansMatchNumericDifferentiation) {
  ImuFactorFixture f;
  const ImuFactor factor(&f.preintegration, Vector3d(0, 0, -9.81));
  const double* parameters[] = {f.pose_i, f.speed_bias_i, f.pose_j, f.speed_bias_j};
  ImuFactor::TangentJacobians analytic;
  factor.residualAndJacobians(parameters, &analytic);
  const Eigen::Matrix<double, 15, 6>* pose_jacobians[] = {&analytic.pose_i, &analytic.pose_j};
  const Eigen::Matrix<double, 15, 9>* speed_bias_jacobians[] = {&analytic.speed_bias_i, &analytic.speed_bias_j};
  const PoseManifold manifold;
  const double h = 1e-6;
  for (int block = 0; block < 4; ++block) {
    const bool is_pose = block % 2 == 0;
    const int tangent_size = is_pose ? kPoseTangentSize : kSpeedBiasSize;
    const int ambient_size = is_pose ? kPoseSize : kSpeedBiasSize;
    for (int k = 0; k < tangent_size; ++k) {
      Vector column = Vector::Zero(15);
      for (const double sign : {1.0, -1.0}) {
        Vector delta = Vector::Zero(tangent_size);
        delta[k] = sign * h;
        Vector moved(ambient_size);
        if (is_pose) {
          manifold.Plus(parameters[block], delta.data(), moved.data());
        } else {
          moved = Eigen::Map<const Vector>(parameters[block], ambient_size) + delta;
        }
        const double* perturbed[] = {parameters[0], parameters[1], parameters[2], parameters[3]};
        perturbed[block] = moved.data();
        column += sign * factor.residualAndJacobians(perturbed, nullptr) / (2 * h);
      }
      const Vector analytic_column =
          is_pose ? Vector(pose_jacobians[block / 2]->col(k)) : Vector(speed_bias_jacobians[block / 2]->col(k));
      EXPECT_LT((column - analytic_column).norm(), 1e-6 * std::max(1.0, column.norm()))
          << "block " << block << " column " << k << "\nnumeric  " << column.transpose() << "\nanalytic "
          << analytic_column.transpose();
    }
  }
}

// What Ceres sees: ambient Jacobians times PlusJacobian give back the whitened tangent ones.
TEST(ImuFactor, AmbientJacobiansReduceToTheTangentOnesOnTheManifold) {
  ImuFactorFixture f;
  const ImuFactor factor(&f.preintegration, Vector3d(0, 0, -9.81));
  const double* parameters[] = {f.pose_i, f.speed_bias_i, f.pose_j, f.speed_bias_j};
  Eigen::Matrix<double, 15, kPoseSize, Eigen::RowMajor> ambient_pose_i, ambient_pose_j;
  Eigen::Matrix<double, 15, kSpeedBiasSize, Eigen::RowMajor> ambient_sb_i, ambient_sb_j;
  double* jacobians[] = {ambient_pose_i.data(), ambient_sb_i.data(), ambient_pose_j.data(), ambient_sb_j.data()};
  Vector15d whitened;
  ASSERT_TRUE(factor.Evaluate(parameters, whitened.data(), jacobians));
  ImuFactor::TangentJacobians tangent;
  const Vector15d r = factor.residualAndJacobians(parameters, &tangent);
  const Matrix15d S = factor.sqrtInformation();
  EXPECT_TRUE(whitened.isApprox(S * r, 1e-12));
  EXPECT_TRUE((S.transpose() * S * f.preintegration.covariance()).isApprox(Matrix15d::Identity(), 1e-6));
  const Eigen::Matrix<double, 15, 6> reduced_i = ambient_pose_i * posePlusJacobian(f.pose_i);
  const Eigen::Matrix<double, 15, 6> reduced_j = ambient_pose_j * posePlusJacobian(f.pose_j);
  EXPECT_TRUE(reduced_i.isApprox(S * tangent.pose_i, 1e-9));
  EXPECT_TRUE(reduced_j.isApprox(S * tangent.pose_j, 1e-9));
  EXPECT_TRUE(ambient_sb_i.isApprox(S * tangent.speed_bias_i, 1e-12));
}

TEST(ImuFactor, BlocksRoundTripANavState) {
  NavState state;
  state.p_world_body = Vector3d(1, 2, 3);
  state.q_world_body = common::expQuaternion(Vector3d(0.1, 0.2, 0.3));
  state.v_world = Vector3d(4, 5, 6);
  state.bias.gyroscope = Vector3d(0.01, 0.02, 0.03);
  state.bias.accelerometer = Vector3d(0.1, 0.2, 0.3);
  double pose[kPoseSize], speed_bias[kSpeedBiasSize];
  navStateToBlocks(state, pose, speed_bias);
  const NavState back = navStateFromBlocks(pose, speed_bias);
  EXPECT_EQ(back.p_world_body, state.p_world_body);
  EXPECT_NEAR(back.q_world_body.angularDistance(state.q_world_body), 0.0, 1e-15);
  EXPECT_EQ(back.v_world, state.v_world);
  EXPECT_EQ(back.bias.gyroscope, state.bias.gyroscope);
  EXPECT_EQ(back.bias.accelerometer, state.bias.accelerometer);
}

}  // namespace
}  // namespace quadtrack::vio
