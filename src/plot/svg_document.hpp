#pragma once
// A minimal SVG writer for the figures of a run. No plotting library in Debian links
// cleanly from C++, and SVG is text any browser opens, so the figures are written as SVG
// elements directly. Coordinates are pixels, y down (SVG's convention).

#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "common/xml_escape.hpp"

namespace quadtrack::plot {

/// An axis-aligned rectangle in pixels: top-left corner and size.
struct PixelRect {
  double left = 0.0;
  double top = 0.0;
  double width = 0.0;
  double height = 0.0;

  /// Right edge, left + width.
  double right() const { return left + width; }
  /// Bottom edge, top + height.
  double bottom() const { return top + height; }
  /// Centre point.
  Eigen::Vector2d center() const { return {left + 0.5 * width, top + 0.5 * height}; }
};

/// How a shape is painted. Every member has an initializer, so that a designated
/// initializer may name only some (GCC's -Wmissing-field-initializers).
struct Style {
  std::string stroke = {};    ///< CSS colour of the outline; empty: no outline
  std::string fill = {};      ///< CSS colour of the inside; empty: not filled
  double stroke_width = 1.0;  ///< px
  double opacity = 1.0;       ///< of the whole element, in [0, 1]
  std::string dash = {};      ///< SVG stroke-dasharray ("6 4"); empty: solid
};

/// Which point of the text its position names.
enum class TextAnchor { kStart, kMiddle, kEnd };

/// How a text is written (initialized members, as Style).
struct TextStyle {
  double size_px = 12.0;
  std::string color = "#222222";
  TextAnchor anchor = TextAnchor::kStart;
  double rotate_deg = 0.0;  ///< clockwise about the text's position (-90: reads bottom to top)
  bool bold = false;
};

/// Text made safe for XML content and attribute values (common/xml_escape.hpp).
using common::escapeXml;

/// Approximate rendered width of a UTF-8 text in a sans-serif font of size_px, from its
/// code-point count; enough to lay out margins and legends without font metrics.
double estimateTextWidth(std::string_view text, double size_px);

/// An SVG document built element by element, in painting order (later elements cover
/// earlier ones). An element with a non-finite coordinate is not written, so the text
/// never holds "nan" or "inf"; callers split lines at gaps before drawing them.
class SvgDocument {
 public:
  /// An empty document of this size in pixels (also its viewBox).
  SvgDocument(double width_px, double height_px);

  /// Open line through the points (at least two).
  void polyline(const std::vector<Eigen::Vector2d>& points, const Style& style);
  /// Straight segment from a to b.
  void line(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Style& style);
  /// Axis-aligned rectangle.
  void rect(const PixelRect& rect, const Style& style);
  /// Closed polygon through the points (at least three).
  void polygon(const std::vector<Eigen::Vector2d>& points, const Style& style);
  /// Circle of radius_px about center.
  void circle(const Eigen::Vector2d& center, double radius_px, const Style& style);
  /// Text at position (its baseline; the anchor picks start, middle or end).
  void text(const Eigen::Vector2d& position, std::string_view text, const TextStyle& style);

  /// Defines a clip region for beginGroup and returns its id.
  std::string defineClipRect(const PixelRect& rect);
  /// Opens a group; its elements are clipped to the region clip_id (empty: not clipped).
  void beginGroup(const std::string& clip_id);
  /// Closes the innermost open group.
  void endGroup();

  /// The complete document; groups still open are closed, so the text is always well formed.
  std::string str() const;

 private:
  void shape(std::string_view tag, const std::string& geometry, const Style& style);

  double width_px_;
  double height_px_;
  std::string body_;
  int open_groups_ = 0;
  int clip_count_ = 0;
};

}  // namespace quadtrack::plot
