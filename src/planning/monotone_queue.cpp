#include "planning/monotone_queue.hpp"

#include <algorithm>
#include <cassert>

namespace quadtrack::planning {
void MonotoneQueue::clear() {
  for (std::vector<Entry>& bucket : buckets_) bucket.clear();
  last_ = 0;
  size_ = 0;
}

int MonotoneQueue::bucketOf(std::uint64_t key) const {
  const std::uint64_t differing = key ^ last_;
  return differing == 0 ? 0 : 64 - __builtin_clzll(differing);
}

void MonotoneQueue::push(const Entry& entry) {
  assert(entry.key >= last_);
  ++size_;
  const int bucket = bucketOf(entry.key);
  buckets_[static_cast<std::size_t>(bucket)].push_back(entry);
}

void MonotoneQueue::refill() {
  std::size_t b = 1;
  while (buckets_[b].empty()) ++b;
  std::vector<Entry>& source = buckets_[b];
  last_ = std::min_element(source.begin(), source.end(), [](const Entry& x, const Entry& y) { return x.key < y.key; })
              ->key;
  // Every entry of bucket b now shares more leading bits with last_: each lands lower.
  for (const Entry& entry : source) {
    const int bucket = bucketOf(entry.key);
    buckets_[static_cast<std::size_t>(bucket)].push_back(entry);
  }
  source.clear();
}

MonotoneQueue::Entry MonotoneQueue::pop() {
  assert(size_ > 0);
  if (buckets_[0].empty()) refill();
  const Entry entry = buckets_[0].back();
  buckets_[0].pop_back();
  --size_;
  return entry;
}

}  // namespace quadtrack::planning
