#pragma once
// A bad radio between companion and vehicle, for tests and studies (--link-loss,
// --link-delay, --link-reorder): datagrams dropped at random, held back, and with
// reordering given a random extra delay of up to the base delay (at least 5 ms), so that
// neighbours swap. Seeded: the same seed drops and delays the same datagrams.

#include <cstdint>
#include <map>
#include <random>
#include <string>
#include <utility>
#include <vector>

namespace quadtrack::mavlink {

/// How the link misbehaves.
struct LinkImpairmentOptions {
  double loss_probability = 0.0;  ///< each datagram, in [0, 1)
  double delay_ms = 0.0;          ///< every datagram, >= 0
  bool reorder = false;
  std::uint64_t seed = 1;

  /// False, with a message naming the option, when a value is out of range.
  bool isValid(std::string* error) const;
  /// True when the link is perfect (no loss, delay or reordering).
  bool perfect() const { return loss_probability == 0.0 && delay_ms == 0.0 && !reorder; }
};

/// What the impairment did.
struct LinkImpairmentStats {
  std::uint64_t offered = 0;
  std::uint64_t dropped = 0;
  std::uint64_t delivered = 0;
};

/// Datagrams in with the time they were sent, out when they arrive.
class LinkImpairment {
 public:
  explicit LinkImpairment(LinkImpairmentOptions options = {});

  /// A datagram sent at now_s (s, any monotonic clock); it may be dropped.
  void push(std::vector<std::uint8_t> datagram, double now_s);
  /// The datagrams that have arrived by now_s, in arrival order.
  std::vector<std::vector<std::uint8_t>> due(double now_s);

  const LinkImpairmentStats& stats() const { return stats_; }

 private:
  LinkImpairmentOptions options_;
  std::mt19937_64 rng_;
  // By arrival time, then by order pushed (a tie keeps the sending order).
  std::map<std::pair<double, std::uint64_t>, std::vector<std::uint8_t>> in_flight_;
  LinkImpairmentStats stats_;
};

}  // namespace quadtrack::mavlink
