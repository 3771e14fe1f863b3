#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "common/angles.hpp"
#include "support/numeric_constants.hpp"

namespace quadtrack::common {
namespace {

using test::kPi;

TEST(WrapAngle, KeepsAnglesInsideTheInterval) {
  EXPECT_EQ(wrapAngle(0.0), 0.0);
  EXPECT_EQ(wrapAngle(1.0), 1.0);
  EXPECT_EQ(wrapAngle(-1.0), -1.0);
  EXPECT_EQ(wrapAngle(kPi), kPi);  // the closed upper end stays
}

TEST(WrapAngle, MapsMinusPiToPi) {
  // The interval is (-π, π]: -π is the one input whose representation must change.
  EXPECT_EQ(wrapAngle(-kPi), kPi);
  EXPECT_EQ(wrapAngle(kPi - 2.0 * kPi), kPi);
}

TEST(WrapAngle, RemovesWholeTurns) {
  EXPECT_NEAR(wrapAngle(2.0 * kPi + 0.5), 0.5, 1e-15);
  EXPECT_NEAR(wrapAngle(-2.0 * kPi - 0.5), -0.5, 1e-15);
  EXPECT_NEAR(wrapAngle(7.0), 7.0 - 2.0 * kPi, 1e-15);
  EXPECT_NEAR(wrapAngle(-7.0), -7.0 + 2.0 * kPi, 1e-15);
  // 3π is π plus a turn; rounding of 3π may put it an ulp either side of ±π.
  EXPECT_NEAR(std::abs(wrapAngle(3.0 * kPi)), kPi, 1e-15);
}

TEST(WrapAngle, RandomAnglesLandInRangeAndDifferByWholeTurns) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle_rad(-1e4, 1e4);
  for (int i = 0; i < 10000; ++i) {
    const double theta_rad = angle_rad(rng);
    const double wrapped_rad = wrapAngle(theta_rad);
    ASSERT_GT(wrapped_rad, -kPi);
    ASSERT_LE(wrapped_rad, kPi);
    const double turns = (theta_rad - wrapped_rad) / (2.0 * kPi);
    // |θ| ≤ 1e4 rad, so the subtraction loses at most ~1e4·ε ≈ 2e-12 rad.
    ASSERT_NEAR(turns, std::round(turns), 1e-12);
    ASSERT_EQ(wrapAngle(wrapped_rad), wrapped_rad);  // idempotent
  }
}

TEST(WrapAngle, NonFiniteInputGivesNan) {
  EXPECT_TRUE(std::isnan(wrapAngle(std::numeric_limits<double>::infinity())));
  EXPECT_TRUE(std::isnan(wrapAngle(std::numeric_limits<double>::quiet_NaN())));
}

TEST(AngleDifference, TakesTheShortWayRound) {
  EXPECT_NEAR(angleDifference(kPi - 0.1, -kPi + 0.1), -0.2, 1e-15);
  EXPECT_NEAR(angleDifference(-kPi + 0.1, kPi - 0.1), 0.2, 1e-15);
  EXPECT_NEAR(angleDifference(0.3, 0.1), 0.2, 1e-15);
}

}  // namespace
}  // namespace quadtrack::common
