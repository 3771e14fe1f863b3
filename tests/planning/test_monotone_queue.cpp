#include <gtest/gtest.h>

#include <queue>
#include <random>
#include <tuple>

#include "planning/monotone_queue.hpp"

namespace quadtrack::planning {
namespace {

// Interleaved pushes and pops in A*'s pattern (keys >= the last popped key) come out in
// the key order of a reference binary heap.
TEST(MonotoneQueue, MatchesAReferenceHeap) {
  std::mt19937_64 rng(3);
  using Key = std::tuple<std::uint64_t, std::uint32_t>;
  for (int trial = 0; trial < 200; ++trial) {
    MonotoneQueue queue;
    std::priority_queue<Key, std::vector<Key>, std::greater<>> reference;
    std::uint64_t last = 0;
    const std::uint64_t spread = trial % 2 == 0 ? 16 : (std::uint64_t{1} << 40);
    std::uint32_t next_value = 0;
    for (int step = 0; step < 2000; ++step) {
      if (reference.empty() || rng() % 3 != 0) {
        const Key item{last + rng() % spread, next_value++};
        queue.push({std::get<0>(item), std::get<1>(item)});
        reference.push(item);
        continue;
      }
      const MonotoneQueue::Entry popped = queue.pop();
      const Key expected = reference.top();
      reference.pop();
      ASSERT_EQ(popped.key, std::get<0>(expected));
      last = popped.key;
      EXPECT_EQ(queue.lastKey(), last);
    }
    EXPECT_EQ(queue.size(), reference.size());
    while (!reference.empty()) {
      ASSERT_EQ(queue.pop().key, std::get<0>(reference.top()));
      reference.pop();
    }
    EXPECT_TRUE(queue.empty());
  }
}

TEST(MonotoneQueue, ClearResets) {
  MonotoneQueue queue;
  queue.push({100, 1});
  EXPECT_EQ(queue.pop().value, 1u);
  EXPECT_EQ(queue.lastKey(), 100u);
  queue.push({200, 2});
  queue.clear();
  EXPECT_TRUE(queue.empty());
  EXPECT_EQ(queue.lastKey(), 0u);
  queue.push({5, 3});
  queue.push({5, 4});
  queue.push({6, 5});
  EXPECT_EQ(queue.pop().value, 4u);  // equal keys: last in, first out
  EXPECT_EQ(queue.pop().value, 3u);
  EXPECT_EQ(queue.pop().value, 5u);
}

}  // namespace
}  // namespace quadtrack::planning
