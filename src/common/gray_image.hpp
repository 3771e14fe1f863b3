#pragma once
// A plain 8-bit grey image value type, so that modules that render or consume images need
// not depend on OpenCV (wrap it without copying: cv::Mat(height, width, CV_8UC1, data)).

#include <cstdint>
#include <vector>

namespace quadtrack::common {

/// width × height grey levels, row-major without padding: pixel (x, y) is pixels[y·width + x].
struct GrayImage {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> pixels;

  GrayImage() = default;
  /// An image of the given size filled with `fill`; negative sizes give an empty image.
  GrayImage(int width_px, int height_px, std::uint8_t fill = 0)
      : width(width_px > 0 && height_px > 0 ? width_px : 0),
        height(width_px > 0 && height_px > 0 ? height_px : 0),
        pixels(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), fill) {}

  /// True when the image holds no pixel.
  bool empty() const { return pixels.empty(); }
  /// Pixel in column x, row y (unchecked: 0 <= x < width, 0 <= y < height).
  std::uint8_t at(int x, int y) const { return pixels[index(x, y)]; }
  /// Writable pixel in column x, row y (unchecked).
  std::uint8_t& at(int x, int y) { return pixels[index(x, y)]; }
  /// Pointer to the first pixel (row-major), for wrapping in other image types.
  const std::uint8_t* data() const { return pixels.data(); }
  /// Writable pointer to the first pixel.
  std::uint8_t* data() { return pixels.data(); }

  /// Equal sizes and pixels.
  friend bool operator==(const GrayImage&, const GrayImage&) = default;

 private:
  std::size_t index(int x, int y) const {
    return static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x);
  }
};

}  // namespace quadtrack::common
