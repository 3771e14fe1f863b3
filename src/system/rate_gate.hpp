#pragma once
// Rate-limited recording: which samples of a stream a recorder keeps (run.mcap's messages,
// the replay's camera images).

#include <cmath>
#include <cstdint>

namespace quadtrack::system {

/// Whether a stream limited to `rate_hz` (<= 0: never) is due at t_ns, its next time being
/// *next_ns; when it is, moves *next_ns on by one period (from t_ns after a gap, so that a
/// gap is not followed by a burst).
inline bool dueAt(std::int64_t t_ns, double rate_hz, std::int64_t* next_ns) {
  if (rate_hz <= 0.0 || t_ns < *next_ns) return false;
  const auto period_ns = static_cast<std::int64_t>(std::llround(1e9 / rate_hz));
  *next_ns += period_ns;
  if (*next_ns <= t_ns) *next_ns = t_ns + period_ns;
  return true;
}

}  // namespace quadtrack::system
