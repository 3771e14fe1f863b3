#include "plot/figure_parts.hpp"

#include <algorithm>
#include <array>

#include <fmt/format.h>

namespace quadtrack::plot::detail {
namespace {

constexpr double kLegendRowPx = 18.0;
constexpr double kLegendSamplePx = 24.0;
constexpr double kLegendTextGapPx = 6.0;

}  // namespace

const std::string& paletteColor(std::size_t index) {
  static const std::array<std::string, 7> kPalette = {"#0072B2", "#D55E00", "#009E73", "#CC79A7",
                                                      "#E69F00", "#56B4E9", "#000000"};
  return kPalette[index % kPalette.size()];
}

std::string dashPattern(double width_px) {
  const double scale = std::max(width_px, 1.0);
  return fmt::format("{:.1f} {:.1f}", 4.0 * scale, 3.0 * scale);
}

double legendWidth(const std::vector<LegendEntry>& entries) {
  double widest = 0.0;
  for (const LegendEntry& entry : entries) widest = std::max(widest, estimateTextWidth(entry.label, kLabelFontPx));
  return entries.empty() ? 0.0 : kLegendSamplePx + kLegendTextGapPx + widest;
}

void drawLegend(SvgDocument& doc, const std::vector<LegendEntry>& entries, const Eigen::Vector2d& top_left) {
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const LegendEntry& entry = entries[i];
    const double y = top_left.y() + (static_cast<double>(i) + 0.5) * kLegendRowPx;
    doc.line({top_left.x(), y}, {top_left.x() + kLegendSamplePx, y},
             Style{.stroke = entry.color, .stroke_width = entry.width, .dash = entry.dashed ? dashPattern(entry.width) : ""});
    doc.text({top_left.x() + kLegendSamplePx + kLegendTextGapPx, y + baselineShift(kLabelFontPx)}, entry.label,
             TextStyle{.size_px = kLabelFontPx});
  }
}

void drawRuns(SvgDocument& doc, const std::vector<std::vector<Eigen::Vector2d>>& runs, const std::string& color,
              double width_px, bool dashed) {
  const Style line{.stroke = color, .stroke_width = width_px, .dash = dashed ? dashPattern(width_px) : ""};
  for (const std::vector<Eigen::Vector2d>& run : runs) {
    if (run.size() == 1) {
      doc.circle(run.front(), std::max(width_px, 1.5), Style{.fill = color});
    } else {
      doc.polyline(run, line);
    }
  }
}

}  // namespace quadtrack::plot::detail
