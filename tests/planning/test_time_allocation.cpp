#include <gtest/gtest.h>

#include <cmath>

#include "planning/time_allocation.hpp"

namespace quadtrack::planning {
namespace {

TEST(TimeAllocation, TrapezoidMatchesTheKinematics) {
  TimeAllocationOptions options;
  options.max_speed = 2.0;
  options.max_acceleration = 1.0;
  // 10 m from rest: 2 s and 2 m accelerating, 6 m cruising in 3 s, 2 s and 2 m braking.
  EXPECT_NEAR(trapezoidTime(10.0, 10.0, 0.0, 0.0, options), 7.0, 1e-12);
  EXPECT_NEAR(trapezoidTime(2.0, 10.0, 0.0, 0.0, options), 2.0, 1e-12);
  EXPECT_NEAR(trapezoidTime(0.5, 10.0, 0.0, 0.0, options), 1.0, 1e-12);  // ½ a t²
  EXPECT_NEAR(trapezoidTime(8.0, 10.0, 0.0, 0.0, options), 5.0, 1e-12);
  EXPECT_NEAR(trapezoidTime(9.5, 10.0, 0.0, 0.0, options), 6.0, 1e-12);  // 0.5 m left: 1 s of braking
  // Too short to cruise: a triangle to the peak sqrt(a·L) = 1 m/s over 1 m.
  EXPECT_NEAR(trapezoidTime(1.0, 1.0, 0.0, 0.0, options), 2.0, 1e-12);
  // Already at cruise speed: no acceleration phase.
  EXPECT_NEAR(trapezoidTime(4.0, 10.0, 2.0, 0.0, options), 2.0, 1e-12);
  // Monotone in s.
  double previous = -1.0;
  for (double s = 0.0; s <= 10.0; s += 0.01) {
    const double t = trapezoidTime(s, 10.0, 0.5, 0.0, options);
    EXPECT_GT(t, previous);
    previous = t;
  }
}

TEST(TimeAllocation, TrapezoidEndsAtTheEndSpeed) {
  TimeAllocationOptions options;
  options.max_speed = 2.0;
  options.max_acceleration = 1.0;
  // From rest to cruise speed: 2 m accelerating in 2 s, then 8 m cruising in 4 s.
  EXPECT_NEAR(trapezoidTime(10.0, 10.0, 0.0, 2.0, options), 6.0, 1e-12);
  // From 2 to 1 m/s: 1.5 m of braking in 1 s after 8.5 m of cruise in 4.25 s.
  EXPECT_NEAR(trapezoidTime(10.0, 10.0, 2.0, 1.0, options), 5.25, 1e-12);
  EXPECT_NEAR(trapezoidTime(8.5, 10.0, 2.0, 1.0, options), 4.25, 1e-12);
  // Too short for the speed change: accelerating (½ t² = 1) or braking (2t - ½ t² = 1) throughout.
  EXPECT_NEAR(trapezoidTime(1.0, 1.0, 0.0, 2.0, options), std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(trapezoidTime(1.0, 1.0, 2.0, 0.0, options), 2.0 - std::sqrt(2.0), 1e-12);
  // A triangle from 1 m/s up to the peak sqrt(a L + (v0² + v1²)/2) = 1.5 m/s and back down.
  EXPECT_NEAR(trapezoidTime(0.625, 1.25, 1.0, 1.0, options), 0.5, 1e-12);
  EXPECT_NEAR(trapezoidTime(1.25, 1.25, 1.0, 1.0, options), 1.0, 1e-12);
  // Continuous and increasing in s across the phase changes.
  double previous = 0.0;
  for (double s = 0.001; s <= 3.0 + 1e-9; s += 0.001) {
    const double t = trapezoidTime(s, 3.0, 0.3, 1.7, options);
    EXPECT_GT(t, previous);
    EXPECT_LT(t - previous, 0.001 / 0.3 + 1e-9);  // never slower than the start speed
    previous = t;
  }
}

TEST(TimeAllocation, SegmentsSumToTheProfileAndRespectTheMinimum) {
  TimeAllocationOptions options;
  options.max_speed = 2.0;
  options.max_acceleration = 1.0;
  options.min_duration = 0.1;
  const std::vector<Eigen::Vector3d> waypoints{{0, 0, 1}, {2, 0, 1}, {2, 6, 1}, {2, 6, 1.001}, {4, 6, 1}};
  const std::vector<double> durations = allocateSegmentTimes(waypoints, 0.0, 0.0, options);
  ASSERT_EQ(durations.size(), 4u);
  EXPECT_NEAR(durations[0], 2.0, 1e-9);  // the first 2 m, accelerating
  EXPECT_NEAR(durations[1], 3.0, 1e-9);  // 6 m cruising
  EXPECT_DOUBLE_EQ(durations[2], 0.1);   // 1 mm: the minimum
  EXPECT_NEAR(durations[3], 2.0, 1e-3);  // the last 2 m, braking
}

}  // namespace
}  // namespace quadtrack::planning
