#pragma once
// Time-series figures of a run as SVG: one panel of lines (tracking error over time), or
// panels stacked over a shared x axis (desired vs estimated position per axis, as the
// paper's Fig. 10).

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace quadtrack::plot {

/// One line of a panel. Members are all initialized, so that a brace initializer may stop
/// after the ones it needs ({"label", x, y}) without a -Wmissing-field-initializers warning.
struct Series {
  std::string label = {};      ///< legend text; empty: not in the legend
  std::vector<double> x = {};  ///< samples, as many as y; a NaN in x or y breaks the line there
  std::vector<double> y = {};
  std::string color = {};      ///< CSS colour; empty: the palette colour of the series' position
  bool dashed = false;
  double width = 1.5;     ///< px, > 0
};

/// Layout and annotation of one panel.
struct LinePlotOptions {
  std::string title = {};
  std::string x_label = {};  ///< e.g. "t [s]"; in a stack, only the bottom panel's is shown
  std::string y_label = {};
  int width_px = 800;   ///< in a stack, every panel has the same width
  int height_px = 320;
  /// Fixed y axis (lo < hi); default: the data's range widened to nice ticks.
  std::optional<std::pair<double, double>> y_range = {};
  /// Events drawn as labelled vertical dashed lines at these x values ("target lost").
  std::vector<std::pair<double, std::string>> x_markers = {};

  /// False, with a message naming the option, when a value is out of range.
  bool isValid(std::string* error) const;
};

/// One panel: axes with ticks and grid, labels, a legend column on the right and the
/// series as lines clipped to the plot area. The x axis spans the data exactly. Series
/// may be empty (legend only). Throws std::invalid_argument for invalid options or a
/// series whose x and y differ in length or whose width is not > 0.
std::string linePlotSvg(const std::vector<Series>& series, const LinePlotOptions& options);

/// Panels stacked top to bottom (panels[i] drawn with options[i]) over one x axis that
/// spans the data of all panels; only the bottom panel labels it. Plot areas are aligned.
/// title (optional) heads the figure. Throws std::invalid_argument as linePlotSvg does,
/// and when there are no panels, the counts differ or the panel widths differ.
std::string stackedLinePlotsSvg(const std::vector<std::vector<Series>>& panels, const std::vector<LinePlotOptions>& options,
                                const std::string& title = {});

}  // namespace quadtrack::plot
