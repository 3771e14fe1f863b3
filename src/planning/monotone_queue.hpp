#pragma once
// A radix heap (Ahuja, Mehlhorn, Orlin and Tarjan, 1990): a priority queue for integer keys
// that are pushed in non-decreasing order of the last key popped, as A* with a consistent
// heuristic and Dijkstra do. Pushes are O(1); each entry moves down at most 64 buckets
// over its life, so pops are amortised O(log C) and touch memory sequentially, unlike a
// binary heap whose sift-down over a large open list is the bottleneck of grid search.

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace quadtrack::planning {

/// Min-priority queue on key: keys must not be pushed below the last popped key. Entries
/// of equal key pop last-in first-out.
class MonotoneQueue {
 public:
  /// One queued item.
  struct Entry {
    std::uint64_t key;
    std::uint32_t value;
  };

  /// Empties the queue and resets the last popped key to 0 (keeps the memory).
  void clear();
  bool empty() const { return size_ == 0; }
  std::size_t size() const { return size_; }
  /// Adds an entry; entry.key must be >= lastKey() (checked in debug builds).
  void push(const Entry& entry);
  /// Removes and returns an entry of smallest key, the last pushed among equals. The queue
  /// must not be empty.
  Entry pop();
  /// The key of the last popped entry (0 before the first pop).
  std::uint64_t lastKey() const { return last_; }

 private:
  // Bucket b > 0 holds keys whose highest bit differing from last_ is bit b - 1; bucket 0
  // holds keys equal to last_.
  static constexpr int kBuckets = 65;
  int bucketOf(std::uint64_t key) const;
  void refill();

  std::array<std::vector<Entry>, kBuckets> buckets_;
  std::uint64_t last_ = 0;
  std::size_t size_ = 0;
};

}  // namespace quadtrack::planning
