#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <string>

#include "system/odometry.hpp"

namespace quadtrack::system {
namespace {

sim::QuadrotorState movingState(double t_s) {
  sim::QuadrotorState state;
  state.p_world = Eigen::Vector3d(t_s, 2.0 * t_s, 1.0);
  state.v_world = Eigen::Vector3d(1.0, 2.0, 0.0);
  state.q_world_body = Eigen::Quaterniond(Eigen::AngleAxisd(0.3 * t_s, Eigen::Vector3d::UnitZ()));
  state.omega_body = Eigen::Vector3d(0.0, 0.0, 0.3);
  return state;
}

TEST(TruthOdometry, IsTheSimulatorsState) {
  TruthOdometry odometry;
  const sim::QuadrotorState truth = movingState(1.5);
  odometry.advance(1'500'000'000, truth);
  const control::VehicleState estimate = odometry.estimate();
  EXPECT_EQ(estimate.p_world, truth.p_world);
  EXPECT_EQ(estimate.v_world, truth.v_world);
  EXPECT_EQ(estimate.q_world_body.coeffs(), truth.q_world_body.coeffs());
  EXPECT_EQ(estimate.omega_body, truth.omega_body);
}

TEST(NoisyTruthOdometry, WithoutNoiseIsTheTruthSource) {
  const NoisyTruthOptions exact;
  EXPECT_TRUE(exact.exact());
  EXPECT_NE(dynamic_cast<TruthOdometry*>(makeTruthOdometry(exact, 1).get()), nullptr);
  NoisyTruthOptions noisy;
  noisy.position_noise_m = 0.01;
  EXPECT_NE(dynamic_cast<NoisyTruthOdometry*>(makeTruthOdometry(noisy, 1).get()), nullptr);
}

// White noise of σ per axis on position and velocity, attitude exact: over 3000 steps the
// sample standard deviation is σ within 5 of its standard errors (σ/√(2n) per axis).
TEST(NoisyTruthOdometry, WhiteNoiseHasItsStandardDeviation) {
  NoisyTruthOptions options;
  options.position_noise_m = 0.02;
  options.velocity_noise_m_s = 0.05;
  NoisyTruthOdometry odometry(options, 7);
  constexpr int kSteps = 3000;
  Eigen::Vector3d sum_p2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d sum_v2 = Eigen::Vector3d::Zero();
  for (int k = 0; k < kSteps; ++k) {
    const sim::QuadrotorState truth = movingState(0.01 * k);
    odometry.advance(10'000'000LL * k, truth);
    const control::VehicleState estimate = odometry.estimate();
    sum_p2 += (estimate.p_world - truth.p_world).cwiseAbs2();
    sum_v2 += (estimate.v_world - truth.v_world).cwiseAbs2();
    ASSERT_LT(estimate.q_world_body.angularDistance(truth.q_world_body), 1e-15);
  }
  const double tolerance = 5.0 / std::sqrt(2.0 * kSteps);
  for (int axis = 0; axis < 3; ++axis) {
    EXPECT_NEAR(std::sqrt(sum_p2[axis] / kSteps) / 0.02, 1.0, tolerance) << axis;
    EXPECT_NEAR(std::sqrt(sum_v2[axis] / kSteps) / 0.05, 1.0, tolerance) << axis;
  }
}

// The bias walks as D·W(t): after t seconds its variance per axis is D²·t. Over 400 seeds
// and 3 axes the sample variance is within 5 standard errors (√(2/n) relative).
TEST(NoisyTruthOdometry, DriftIsARandomWalkOfItsRate) {
  NoisyTruthOptions options;
  options.drift_m_per_sqrt_s = 0.01;
  options.step_s = 0.01;
  constexpr int kSeeds = 400;
  constexpr int kSteps = 400;  // 4 s
  double sum_squares = 0.0;
  for (int seed = 0; seed < kSeeds; ++seed) {
    NoisyTruthOdometry odometry(options, static_cast<std::uint64_t>(seed));
    for (int k = 0; k < kSteps; ++k) odometry.advance(10'000'000LL * k, movingState(0.0));
    sum_squares += odometry.bias().squaredNorm();
  }
  const double variance = sum_squares / (3.0 * kSeeds);
  const double expected = 0.01 * 0.01 * kSteps * options.step_s;
  EXPECT_NEAR(variance / expected, 1.0, 5.0 * std::sqrt(2.0 / (3.0 * kSeeds)));
}

TEST(NoisyTruthOdometry, SameSeedSameEstimates) {
  NoisyTruthOptions options;
  options.position_noise_m = 0.02;
  options.drift_m_per_sqrt_s = 0.01;
  NoisyTruthOdometry a(options, 42);
  NoisyTruthOdometry b(options, 42);
  NoisyTruthOdometry c(options, 43);
  bool differs = false;
  for (int k = 0; k < 50; ++k) {
    a.advance(10'000'000LL * k, movingState(0.01 * k));
    b.advance(10'000'000LL * k, movingState(0.01 * k));
    c.advance(10'000'000LL * k, movingState(0.01 * k));
    ASSERT_EQ(a.estimate().p_world, b.estimate().p_world);
    differs = differs || a.estimate().p_world != c.estimate().p_world;
  }
  EXPECT_TRUE(differs);
}

TEST(NoisyTruthOptions, RejectsNegativeOrNonFiniteNoise) {
  std::string error;
  NoisyTruthOptions options;
  EXPECT_TRUE(options.isValid(&error)) << error;
  options.velocity_noise_m_s = -0.1;
  EXPECT_FALSE(options.isValid(&error));
  EXPECT_NE(error.find("odometry noise"), std::string::npos) << error;
  options.velocity_noise_m_s = 0.0;
  options.drift_m_per_sqrt_s = std::nan("");
  EXPECT_FALSE(options.isValid(&error));
  options.drift_m_per_sqrt_s = 0.0;
  options.step_s = 0.0;
  EXPECT_FALSE(options.isValid(&error));
}

}  // namespace
}  // namespace quadtrack::system
