#pragma once
// Pieces shared by the line and the scene plots, internal to the plot module: font sizes,
// the default palette, the legend column and lines with gaps.

#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "plot/svg_document.hpp"

namespace quadtrack::plot::detail {

constexpr double kTitleFontPx = 14.0;
constexpr double kLabelFontPx = 12.0;
constexpr double kTickFontPx = 11.0;
constexpr const char* kAxisColor = "#444444";
constexpr const char* kGridColor = "#e3e3e3";
constexpr int kMaxFigureSizePx = 10000;  ///< largest width or height a figure accepts
constexpr double kLegendGapPx = 14.0;    ///< between the plot area and its legend

/// The colour of series number index when none is given: the Okabe–Ito palette, safe for
/// the common colour-vision deficiencies (its yellow left out: too pale on white).
const std::string& paletteColor(std::size_t index);

/// A stroke-dasharray for a dashed line of this width, scaled so thick dashes stay dashes.
std::string dashPattern(double width_px);

/// Offset from a text's baseline to put its middle at a given y (no dominant-baseline,
/// which viewers support unevenly).
inline double baselineShift(double size_px) { return 0.35 * size_px; }

/// One legend row: a sample of the line and its label.
struct LegendEntry {
  std::string label = {};
  std::string color = {};
  bool dashed = false;
  double width = 1.5;
};

/// Width in px of the legend column drawn for these entries (0 when there are none).
double legendWidth(const std::vector<LegendEntry>& entries);

/// Draws the entries as a column whose top-left corner is top_left.
void drawLegend(SvgDocument& doc, const std::vector<LegendEntry>& entries, const Eigen::Vector2d& top_left);

/// Draws each run as one line; a run of a single point as a dot, so that an isolated
/// sample between two gaps stays visible.
void drawRuns(SvgDocument& doc, const std::vector<std::vector<Eigen::Vector2d>>& runs, const std::string& color,
              double width_px, bool dashed);

}  // namespace quadtrack::plot::detail
