#include "plot/svg_document.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

#include <fmt/format.h>

namespace quadtrack::plot {
namespace {

// Coordinates to 0.1 px (about 4 significant digits at figure sizes, below what a screen
// shows); style values (opacity, widths) to 0.01.
constexpr int kCoordinateDecimals = 1;
constexpr int kStyleDecimals = 2;

// Fixed-point text without trailing zeros and without "-0", so the file stays small.
std::string number(double value, int decimals) {
  std::string text = fmt::format("{:.{}f}", value, decimals);
  if (text.find('.') != std::string::npos) {
    while (text.back() == '0') text.pop_back();
    if (text.back() == '.') text.pop_back();
  }
  if (text == "-0") text = "0";
  return text;
}

std::string coordinate(double value) { return number(value, kCoordinateDecimals); }

bool allFinite(const std::vector<Eigen::Vector2d>& points) {
  for (const Eigen::Vector2d& p : points) {
    if (!p.allFinite()) return false;
  }
  return true;
}

std::string pointList(const std::vector<Eigen::Vector2d>& points) {
  std::string text;
  for (const Eigen::Vector2d& p : points) {
    if (!text.empty()) text += ' ';
    text += coordinate(p.x()) + ',' + coordinate(p.y());
  }
  return text;
}

// The paint attributes of a style; an empty colour means "none" (SVG fills by default).
std::string styleAttributes(const Style& style) {
  std::string text = fmt::format(R"( fill="{}")", style.fill.empty() ? "none" : escapeXml(style.fill));
  if (!style.stroke.empty()) {
    text += fmt::format(R"( stroke="{}" stroke-width="{}")", escapeXml(style.stroke),
                        number(std::isfinite(style.stroke_width) ? style.stroke_width : 1.0, kStyleDecimals));
    if (!style.dash.empty()) text += fmt::format(R"( stroke-dasharray="{}")", escapeXml(style.dash));
  }
  if (style.opacity < 1.0) text += fmt::format(R"( opacity="{}")", number(std::max(style.opacity, 0.0), kStyleDecimals));
  return text;
}

const char* anchorName(TextAnchor anchor) {
  switch (anchor) {
    case TextAnchor::kStart: return "start";
    case TextAnchor::kMiddle: return "middle";
    case TextAnchor::kEnd: return "end";
  }
  return "start";
}

}  // namespace


double estimateTextWidth(std::string_view text, double size_px) {
  // UTF-8 continuation bytes (10xxxxxx) do not start a character.
  std::size_t characters = 0;
  for (const char c : text) {
    if ((static_cast<unsigned char>(c) & 0xC0) != 0x80) ++characters;
  }
  return 0.6 * size_px * static_cast<double>(characters);  // average sans-serif advance
}

SvgDocument::SvgDocument(double width_px, double height_px) : width_px_(width_px), height_px_(height_px) {}

void SvgDocument::shape(std::string_view tag, const std::string& geometry, const Style& style) {
  body_ += fmt::format("<{} {}{}/>\n", tag, geometry, styleAttributes(style));
}

void SvgDocument::polyline(const std::vector<Eigen::Vector2d>& points, const Style& style) {
  if (points.size() < 2 || !allFinite(points)) return;
  shape("polyline", fmt::format(R"(points="{}")", pointList(points)), style);
}

void SvgDocument::line(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Style& style) {
  if (!a.allFinite() || !b.allFinite()) return;
  shape("line",
        fmt::format(R"(x1="{}" y1="{}" x2="{}" y2="{}")", coordinate(a.x()), coordinate(a.y()), coordinate(b.x()),
                    coordinate(b.y())),
        style);
}

void SvgDocument::rect(const PixelRect& rect, const Style& style) {
  if (!Eigen::Vector4d(rect.left, rect.top, rect.width, rect.height).allFinite()) return;
  shape("rect",
        fmt::format(R"(x="{}" y="{}" width="{}" height="{}")", coordinate(rect.left), coordinate(rect.top),
                    coordinate(rect.width), coordinate(rect.height)),
        style);
}

void SvgDocument::polygon(const std::vector<Eigen::Vector2d>& points, const Style& style) {
  if (points.size() < 3 || !allFinite(points)) return;
  shape("polygon", fmt::format(R"(points="{}")", pointList(points)), style);
}

void SvgDocument::circle(const Eigen::Vector2d& center, double radius_px, const Style& style) {
  if (!center.allFinite() || !std::isfinite(radius_px)) return;
  shape("circle", fmt::format(R"(cx="{}" cy="{}" r="{}")", coordinate(center.x()), coordinate(center.y()), coordinate(radius_px)),
        style);
}

void SvgDocument::text(const Eigen::Vector2d& position, std::string_view text, const TextStyle& style) {
  if (!position.allFinite() || !std::isfinite(style.size_px) || !std::isfinite(style.rotate_deg)) return;
  const std::string x = coordinate(position.x());
  const std::string y = coordinate(position.y());
  std::string attributes = fmt::format(R"(x="{}" y="{}" font-size="{}" fill="{}")", x, y, number(style.size_px, kStyleDecimals),
                                       escapeXml(style.color));
  if (style.anchor != TextAnchor::kStart) attributes += fmt::format(R"( text-anchor="{}")", anchorName(style.anchor));
  if (style.bold) attributes += R"( font-weight="bold")";
  if (style.rotate_deg != 0.0) {
    attributes += fmt::format(R"svg( transform="rotate({} {} {})")svg", number(style.rotate_deg, kStyleDecimals), x, y);
  }
  body_ += fmt::format("<text {}>{}</text>\n", attributes, escapeXml(text));
}

std::string SvgDocument::defineClipRect(const PixelRect& rect) {
  const std::string id = fmt::format("clip{}", clip_count_++);
  body_ += fmt::format(R"(<defs><clipPath id="{}">)", id);
  this->rect(rect, Style{.fill = "#000000"});
  body_ += "</clipPath></defs>\n";
  return id;
}

void SvgDocument::beginGroup(const std::string& clip_id) {
  body_ += clip_id.empty() ? std::string("<g>\n") : fmt::format(R"svg(<g clip-path="url(#{})">)svg" "\n", escapeXml(clip_id));
  ++open_groups_;
}

void SvgDocument::endGroup() {
  assert(open_groups_ > 0 && "endGroup without beginGroup");
  if (open_groups_ == 0) return;
  body_ += "</g>\n";
  --open_groups_;
}

std::string SvgDocument::str() const {
  std::string text = fmt::format(
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      R"(<svg xmlns="http://www.w3.org/2000/svg" width="{0}" height="{1}" viewBox="0 0 {0} {1}" )"
      R"(font-family="DejaVu Sans, Arial, sans-serif" stroke-linejoin="round">)"
      "\n",
      coordinate(width_px_), coordinate(height_px_));
  text += body_;
  for (int i = 0; i < open_groups_; ++i) text += "</g>\n";
  text += "</svg>\n";
  return text;
}

}  // namespace quadtrack::plot
