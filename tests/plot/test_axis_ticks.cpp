#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "plot/axis_ticks.hpp"
#include "support/numeric_constants.hpp"

namespace quadtrack::plot {
namespace {

using test::kInf;
using test::kNaN;

TEST(NiceStep, PicksTheSmallestNiceStepCoveringTheTarget) {
  EXPECT_EQ(niceStep(9.7, 5).mantissa, 2);  // 1.94 -> 2
  EXPECT_EQ(niceStep(9.7, 5).exponent, 0);
  // Exactly 2 per interval stays 2 (not 5); 0.3 / 3 = 0.09999999999999999 stays 0.1.
  EXPECT_EQ(niceStep(10.0, 5).mantissa, 2);
  EXPECT_EQ(niceStep(0.3, 3).mantissa, 1);
  EXPECT_EQ(niceStep(0.3, 3).exponent, -1);
  EXPECT_EQ(niceStep(7.0, 1).mantissa, 1);  // 7 -> 10
  EXPECT_EQ(niceStep(7.0, 1).exponent, 1);
  EXPECT_EQ(niceStep(0.06, 5).value(), 0.02);
}

TEST(NiceTicks, ZeroToNinePointSeven) {
  const AxisTicks ticks = niceTicks(0.0, 9.7);
  EXPECT_EQ(ticks.values, (std::vector<double>{0, 2, 4, 6, 8, 10}));
  EXPECT_EQ(ticks.lo, 0.0);
  EXPECT_EQ(ticks.hi, 10.0);
  EXPECT_EQ(ticks.decimals, 0);
}

TEST(NiceTicks, SmallRangeAcrossZero) {
  const AxisTicks ticks = niceTicks(-0.013, 0.047);
  // Each tick is the double nearest its decimal value, not an accumulated sum.
  EXPECT_EQ(ticks.values, (std::vector<double>{-0.02, 0.0, 0.02, 0.04, 0.06}));
  EXPECT_EQ(ticks.lo, -0.02);
  EXPECT_EQ(ticks.hi, 0.06);
  EXPECT_EQ(ticks.decimals, 2);
  EXPECT_EQ(tickLabel(ticks.values[0], ticks.decimals), "-0.02");
  EXPECT_EQ(tickLabel(ticks.values[1], ticks.decimals), "0.00");
}

TEST(NiceTicks, DecimalTicksAreExact) {
  EXPECT_EQ(niceTicks(0.0, 1.0).values, (std::vector<double>{0.0, 0.2, 0.4, 0.6, 0.8, 1.0}));
}

TEST(NiceTicks, DegenerateRangesArePadded) {
  // All values equal: widened by 10 % of the value, then to nice ticks around it.
  EXPECT_EQ(niceTicks(3.0, 3.0).values, (std::vector<double>{2.6, 2.8, 3.0, 3.2, 3.4}));
  EXPECT_EQ(niceTicks(0.0, 0.0).values, (std::vector<double>{-1.0, -0.5, 0.0, 0.5, 1.0}));
  EXPECT_EQ(niceTicks(-5.0, -5.0).values, (std::vector<double>{-5.6, -5.4, -5.2, -5.0, -4.8, -4.6, -4.4}));
  // A width of 1e-12 of the magnitude would only give rounding noise as ticks.
  const AxisTicks wide = niceTicks(1e9, 1e9 + 1e-3);
  EXPECT_LE(wide.lo, 1e9);
  EXPECT_GE(wide.hi, 1e9);
  EXPECT_GE(wide.step.value(), 1e7);
  EXPECT_GE(wide.values.size(), 2u);
}

TEST(NiceTicks, BoundedCountCoveringTheData) {
  std::mt19937 random(7);
  std::uniform_real_distribution<double> exponent(-6.0, 6.0);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int trial = 0; trial < 2000; ++trial) {
    const double scale = std::pow(10.0, exponent(random));
    double lo = unit(random) * scale;
    double hi = unit(random) * scale;
    if (lo > hi) std::swap(lo, hi);
    const int target = 2 + trial % 9;
    const AxisTicks ticks = niceTicks(lo, hi, target);
    ASSERT_GE(ticks.values.size(), 2u);
    EXPECT_LE(static_cast<int>(ticks.values.size()) - 1, target + 2) << lo << " " << hi << " " << target;
    EXPECT_EQ(ticks.values.front(), ticks.lo);
    EXPECT_EQ(ticks.values.back(), ticks.hi);
    EXPECT_LE(ticks.lo, lo);
    EXPECT_GE(ticks.hi, hi);
    EXPECT_TRUE(ticks.step.mantissa == 1 || ticks.step.mantissa == 2 || ticks.step.mantissa == 5);
  }
}

TEST(TicksWithin, KeepsTheRange) {
  const AxisTicks ticks = ticksWithin(0.05, 0.95, niceStep(0.9, 5));
  EXPECT_EQ(ticks.lo, 0.05);
  EXPECT_EQ(ticks.hi, 0.95);
  EXPECT_EQ(ticks.values, (std::vector<double>{0.2, 0.4, 0.6, 0.8}));
  // The ends count when they are multiples of the step.
  EXPECT_EQ(ticksWithin(0.0, 45.0, niceStep(45.0, 5)).values, (std::vector<double>{0, 10, 20, 30, 40}));
  EXPECT_EQ(ticksWithin(-0.3, 0.3, TickStep{1, -1}).values, (std::vector<double>{-0.3, -0.2, -0.1, 0.0, 0.1, 0.2, 0.3}));
}

TEST(FiniteRange, IgnoresNaNAndInfinity) {
  const std::vector<double> values = {kNaN, 2.0, kInf, -1.0, -kInf, 0.5};
  const auto range = finiteRange(values);
  ASSERT_TRUE(range.has_value());
  EXPECT_EQ(range->first, -1.0);
  EXPECT_EQ(range->second, 2.0);
  EXPECT_FALSE(finiteRange(std::vector<double>{kNaN, kInf}).has_value());
  EXPECT_FALSE(finiteRange(std::vector<double>{}).has_value());
}

TEST(PaddedRange, HandlesBadInput) {
  EXPECT_EQ(paddedRange(kNaN, 1.0), std::pair(0.0, 1.0));
  EXPECT_EQ(paddedRange(2.0, 1.0), std::pair(1.0, 2.0));
  const auto huge = paddedRange(-1e308, 1e308);
  EXPECT_TRUE(std::isfinite(huge.second - huge.first));
  EXPECT_EQ(niceTicks(-1e308, 1e308).values.size(), 5u);  // -1e300 .. 1e300 in steps of 5e299
}

TEST(TickLabel, NeverNegativeZero) {
  EXPECT_EQ(tickLabel(-0.0001, 2), "0.00");
  EXPECT_EQ(tickLabel(-0.0, 0), "0");
  EXPECT_EQ(tickLabel(-1.5, 1), "-1.5");
  EXPECT_EQ(tickLabel(0.30000000000000004, 1), "0.3");
  EXPECT_EQ(tickLabel(2000.0, 0), "2000");
}

}  // namespace
}  // namespace quadtrack::plot
