#pragma once
// The random numbers the simulator's noise models share: a counter-based hash, and normal
// draws in an order fixed by the code (never inside one Eigen expression, whose evaluation
// order is unspecified), so that a seed gives the same numbers on every compiler.

#include <cstdint>
#include <random>

#include <Eigen/Core>

namespace quadtrack::common {

/// SplitMix64's output function (Steele, Lea, Flood 2014): a bijective 64-bit mix whose
/// every output bit depends on every input bit, used as a counter-based random generator.
inline std::uint64_t mixBits(std::uint64_t x) {
  x ^= x >> 30;
  x *= 0xbf58476d1ce4e5b9ULL;
  x ^= x >> 27;
  x *= 0x94d049bb133111ebULL;
  x ^= x >> 31;
  return x;
}

/// Three standard normal draws (x, then y, then z) from `normal`, whose cached second draw
/// carries over between calls (a simulator's persistent noise stream).
inline Eigen::Vector3d standardNormal3(std::mt19937_64& rng, std::normal_distribution<double>& normal) {
  const double x = normal(rng);
  const double y = normal(rng);
  const double z = normal(rng);
  return Eigen::Vector3d(x, y, z);
}

/// Three standard normal draws from a distribution of their own (nothing carried over).
inline Eigen::Vector3d standardNormal3(std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  return standardNormal3(rng, normal);
}

}  // namespace quadtrack::common
