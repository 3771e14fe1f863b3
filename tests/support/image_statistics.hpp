#pragma once
// Statistics of rendered images that the sensor tests compare: what motion blur, gain and
// noise change.

#include <cmath>
#include <cstdint>
#include <cstdlib>

#include "common/gray_image.hpp"

namespace quadtrack::test {

/// Mean grey level.
inline double meanGrey(const common::GrayImage& image) {
  double sum = 0.0;
  for (const std::uint8_t p : image.pixels) sum += p;
  return sum / static_cast<double>(image.pixels.size());
}

/// Mean squared horizontal gradient, grey levels² per pixel: what motion blur takes away.
inline double horizontalGradientEnergy(const common::GrayImage& image) {
  double sum = 0.0;
  for (int y = 0; y < image.height; ++y) {
    for (int x = 1; x < image.width; ++x) {
      const double d = static_cast<double>(image.at(x, y)) - image.at(x - 1, y);
      sum += d * d;
    }
  }
  return sum / static_cast<double>(image.pixels.size());
}

/// Mean absolute grey-level difference of two images of one size.
inline double meanAbsoluteDifference(const common::GrayImage& a, const common::GrayImage& b) {
  double sum = 0.0;
  for (std::size_t i = 0; i < a.pixels.size(); ++i) sum += std::abs(static_cast<double>(a.pixels[i]) - b.pixels[i]);
  return sum / static_cast<double>(a.pixels.size());
}

}  // namespace quadtrack::test
