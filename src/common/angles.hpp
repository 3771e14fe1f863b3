#pragma once
// Planar angles: wrapping to the half-open interval (-π, π], so that a heading has one
// representation and the difference of two headings is the short way round.

#include <cmath>
#include <numbers>

namespace quadtrack::common {

/// theta_rad wrapped to (-π, π]; NaN for a non-finite input.
inline double wrapAngle(double theta_rad) {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  // std::remainder is exact and lands in [-π, π]; only the closed lower end needs moving.
  double wrapped_rad = std::remainder(theta_rad, kTwoPi);
  if (wrapped_rad <= -std::numbers::pi) wrapped_rad += kTwoPi;
  return wrapped_rad;
}

/// The signed angle from b_rad to a_rad, the short way round, in (-π, π].
inline double angleDifference(double a_rad, double b_rad) { return wrapAngle(a_rad - b_rad); }

}  // namespace quadtrack::common
