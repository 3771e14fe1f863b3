#include <gtest/gtest.h>

#include <cstddef>
#include <stdexcept>
#include <vector>

#include "common/decimating_series.hpp"

namespace quadtrack::common {
namespace {

TEST(DecimatingSeries, KeepsEveryValueUntilItFills) {
  DecimatingSeries<int> series(8);
  for (int k = 0; k < 8; ++k) series.push(k);
  EXPECT_EQ(series.values(), (std::vector<int>{0, 1, 2, 3, 4, 5, 6, 7}));
  EXPECT_EQ(series.stride(), 1u);
  EXPECT_EQ(series.pushed(), 8u);
}

// Whatever was pushed, it holds the values at indices 0, s, 2s, ... (the pushed values are
// their indices here), no more than the capacity, and at least half of it once it filled.
TEST(DecimatingSeries, HoldsAUniformSubsampleOfBoundedSize) {
  for (const std::size_t capacity : {2u, 3u, 8u, 100u}) {
    DecimatingSeries<std::size_t> series(capacity);
    for (std::size_t n = 0; n < 5000; ++n) {
      series.push(n);
      const std::vector<std::size_t>& held = series.values();
      ASSERT_LE(held.size(), capacity);
      ASSERT_GE(held.size(), std::min(n + 1, (capacity + 1) / 2));
      for (std::size_t j = 0; j < held.size(); ++j) ASSERT_EQ(held[j], j * series.stride()) << capacity << " " << n;
      // The last value pushed that falls on the stride is held: nothing recent is lost.
      ASSERT_EQ(held.back(), (n / series.stride()) * series.stride());
    }
    EXPECT_EQ(series.pushed(), 5000u);
  }
}

TEST(DecimatingSeries, RefusesACapacityThatCannotMakeRoom) {
  EXPECT_THROW(DecimatingSeries<int>(0), std::invalid_argument);
  EXPECT_THROW(DecimatingSeries<int>(1), std::invalid_argument);
  EXPECT_NO_THROW(DecimatingSeries<int>(2));
}

}  // namespace
}  // namespace quadtrack::common
