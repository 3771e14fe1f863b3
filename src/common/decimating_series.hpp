#pragma once
// A series of a run's values in bounded memory: every value until `capacity` are held, then
// every second of them is dropped and only every second value is taken from then on, and so
// on (the stride doubling each time the series fills). What it holds is always a uniform
// subsample of everything pushed, the values at indices 0, s, 2s, ... for a stride s, so a
// mean, a quantile or an alignment over it estimates the whole run's (without bias unless
// the values repeat with a period of a power of two steps, which the stride would alias),
// and a run shorter than the capacity keeps every value. An hour-long flight's per-step records
// (issue 23's soak) then take the same memory as a five-minute one's.

#include <cstddef>
#include <stdexcept>
#include <utility>
#include <vector>

namespace quadtrack::common {

/// A uniform subsample, at most `capacity` values, of the values pushed in order.
template <typename T>
class DecimatingSeries {
 public:
  /// Throws std::invalid_argument for a capacity below 2 (halving one value keeps it: the
  /// series would never make room).
  explicit DecimatingSeries(std::size_t capacity) : capacity_(capacity) {
    if (capacity < 2) throw std::invalid_argument("DecimatingSeries capacity must be >= 2");
  }

  /// Offers the next value: kept when its index is a multiple of the stride.
  void push(T value) {
    const std::size_t index = pushed_++;
    if (index % stride_ != 0) return;
    if (values_.size() == capacity_) {
      halve();
      if (index % stride_ != 0) return;
    }
    values_.push_back(std::move(value));
  }

  /// The values held: those pushed at indices 0, stride(), 2·stride(), ...
  const std::vector<T>& values() const { return values_; }
  /// Every how many pushed values one is held (1 until the series first fills).
  std::size_t stride() const { return stride_; }
  /// How many values were pushed.
  std::size_t pushed() const { return pushed_; }
  /// True before the first push.
  bool empty() const { return values_.empty(); }

 private:
  // Keeps the values at even positions, those at indices that are multiples of twice the
  // stride (ceil(size / 2) of them), and doubles the stride.
  void halve() {
    std::size_t kept = 0;
    for (std::size_t k = 0; k < values_.size(); k += 2) values_[kept++] = std::move(values_[k]);
    values_.resize(kept);
    stride_ *= 2;
  }

  std::size_t capacity_;
  std::size_t stride_ = 1;
  std::size_t pushed_ = 0;
  std::vector<T> values_;
};

}  // namespace quadtrack::common
