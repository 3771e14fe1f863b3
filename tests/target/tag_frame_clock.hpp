#pragma once
// The tag camera's frame clock of the target suites: 30 Hz detections on a nanosecond clock.

#include <cmath>
#include <cstdint>

namespace quadtrack::test {

inline constexpr double kTagFrameRateHz = 30.0;  ///< the tag camera's rate

/// Time stamp of frame k, ns.
inline std::int64_t tagFrameTimeNs(int k) { return std::llround(k * 1e9 / kTagFrameRateHz); }
/// A nanosecond time as seconds.
inline double nsToS(std::int64_t t_ns) { return static_cast<double>(t_ns) * 1e-9; }

}  // namespace quadtrack::test
