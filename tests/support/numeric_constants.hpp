#pragma once
// The numeric constants the suites share (one definition, so that a suite's files can be
// compiled as one translation unit).

#include <limits>
#include <numbers>

namespace quadtrack::test {

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
inline constexpr double kInf = std::numeric_limits<double>::infinity();
inline constexpr double kEps = std::numeric_limits<double>::epsilon();  ///< of 1.0

}  // namespace quadtrack::test
