#include "plot/line_plot.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>

#include <Eigen/Core>
#include <fmt/format.h>

#include "common/validation.hpp"
#include "plot/axis_ticks.hpp"
#include "plot/figure_parts.hpp"
#include "plot/svg_document.hpp"

namespace quadtrack::plot {
namespace {

using detail::kAxisColor;
using detail::kGridColor;
using detail::kLabelFontPx;
using detail::kTickFontPx;
using detail::kLegendGapPx;
using detail::kMaxFigureSizePx;
using detail::kTitleFontPx;

constexpr int kMinWidthPx = 200;
constexpr int kMinHeightPx = 100;

constexpr double kFigureTitleBandPx = 30.0;
constexpr double kPanelTitleBandPx = 26.0;
constexpr double kPanelTopGapPx = 10.0;
constexpr double kPanelBottomGapPx = 10.0;
constexpr double kTickLabelBandPx = 20.0;  // below the bottom panel
constexpr double kAxisLabelBandPx = 20.0;
constexpr double kOuterMarginPx = 8.0;
constexpr double kAxisTickLengthPx = 4.0;
constexpr double kTickLabelGapPx = 7.0;
constexpr double kRightMarginPx = 14.0;
// About one tick per this many pixels of axis: dense enough to read values off, sparse
// enough that the labels do not touch.
constexpr double kPxPerXTick = 100.0;
constexpr double kPxPerYTick = 55.0;

// The pixel of a data point: x grows to the right, y upward (SVG's y grows downward).
struct DataToPixel {
  PixelRect plot;
  double x_lo, x_hi, y_lo, y_hi;

  Eigen::Vector2d operator()(double x, double y) const {
    return {plot.left + (x - x_lo) / (x_hi - x_lo) * plot.width, plot.bottom() - (y - y_lo) / (y_hi - y_lo) * plot.height};
  }
};

bool inside(const Eigen::Vector2d& p, const PixelRect& rect) {
  return p.x() >= rect.left && p.x() <= rect.right() && p.y() >= rect.top && p.y() <= rect.bottom();
}

// The part of segment a → b inside rect (Liang–Barsky), or nullopt when it misses.
struct ClippedSegment {
  Eigen::Vector2d start, end;
  bool start_moved = false;  // start is where the segment enters the rect, not a
  bool end_moved = false;    // end is where it leaves the rect, not b
};

std::optional<ClippedSegment> clipSegment(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const PixelRect& rect) {
  const Eigen::Vector2d d = b - a;
  if (!d.allFinite()) return std::nullopt;
  // Edge i bounds the parameter t of a + t d by q[i] / p[i]: left, right, top, bottom.
  const double p[4] = {-d.x(), d.x(), -d.y(), d.y()};
  const double q[4] = {a.x() - rect.left, rect.right() - a.x(), a.y() - rect.top, rect.bottom() - a.y()};
  const double edge[4] = {rect.left, rect.right(), rect.top, rect.bottom()};
  double t0 = 0.0;
  double t1 = 1.0;
  int edge0 = -1;
  int edge1 = -1;
  for (int i = 0; i < 4; ++i) {
    if (p[i] == 0.0) {
      if (q[i] < 0.0) return std::nullopt;  // parallel to this edge and outside it
    } else if (const double t = q[i] / p[i]; p[i] < 0.0 && t > t0) {
      t0 = t;
      edge0 = i;
    } else if (p[i] > 0.0 && t < t1) {
      t1 = t;
      edge1 = i;
    }
  }
  if (t0 > t1) return std::nullopt;
  // A crossing point lies on its edge exactly: a + t d alone can miss it by far more than
  // a pixel when a and b are huge (1e300 in data units), so that coordinate is set and the
  // other one kept inside.
  const auto crossing = [&](double t, int i) {
    Eigen::Vector2d c = a + t * d;
    c[i / 2] = edge[i];
    return Eigen::Vector2d(std::clamp(c.x(), rect.left, rect.right()), std::clamp(c.y(), rect.top, rect.bottom()));
  };
  return ClippedSegment{edge0 < 0 ? a : crossing(t0, edge0), edge1 < 0 ? b : crossing(t1, edge1), edge0 >= 0, edge1 >= 0};
}

// The series in pixels, cut into runs: at every sample with a NaN (a gap in the data) and
// wherever the line leaves the plot area. Clipping here, not only by the SVG clip path,
// keeps far-off values from writing huge coordinates.
std::vector<std::vector<Eigen::Vector2d>> clippedRuns(const Series& series, const DataToPixel& to_pixel) {
  const PixelRect& rect = to_pixel.plot;
  std::vector<Eigen::Vector2d> pixels(series.x.size());
  for (std::size_t i = 0; i < pixels.size(); ++i) pixels[i] = to_pixel(series.x[i], series.y[i]);
  const auto drawable = [&](std::size_t i) { return i < pixels.size() && pixels[i].allFinite(); };

  std::vector<std::vector<Eigen::Vector2d>> runs;
  bool continues = false;  // the last run ends at the previous sample
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    const bool isolated = drawable(i) && (i == 0 || !drawable(i - 1)) && !drawable(i + 1);
    if (isolated && inside(pixels[i], rect)) runs.push_back({pixels[i]});
    const std::optional<ClippedSegment> piece =
        i > 0 && drawable(i - 1) && drawable(i) ? clipSegment(pixels[i - 1], pixels[i], rect) : std::nullopt;
    if (!piece) {
      continues = false;
      continue;
    }
    if (!continues || piece->start_moved) runs.push_back({piece->start});
    runs.back().push_back(piece->end);
    continues = !piece->end_moved;
  }
  return runs;
}

// Appends the x (of_x) or the y of every sample that can be drawn: x and y both finite.
void appendDrawable(const std::vector<Series>& panel, bool of_x, std::vector<double>* values) {
  for (const Series& s : panel) {
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (std::isfinite(s.x[i]) && std::isfinite(s.y[i])) values->push_back(of_x ? s.x[i] : s.y[i]);
    }
  }
}

void checkInputs(const std::vector<std::vector<Series>>& panels, const std::vector<LinePlotOptions>& options) {
  if (panels.empty()) throw std::invalid_argument("line plot: no panels");
  if (panels.size() != options.size()) {
    throw std::invalid_argument(fmt::format("line plot: {} panels but {} options", panels.size(), options.size()));
  }
  for (std::size_t p = 0; p < panels.size(); ++p) {
    std::string error;
    if (!options[p].isValid(&error)) throw std::invalid_argument(fmt::format("line plot panel {}: {}", p, error));
    if (options[p].width_px != options.front().width_px) {
      throw std::invalid_argument(fmt::format("line plot panel {}: width_px differs from the first panel's", p));
    }
    for (const Series& s : panels[p]) {
      if (s.x.size() != s.y.size()) {
        throw std::invalid_argument(
            fmt::format("line plot series \"{}\": {} x values but {} y values", s.label, s.x.size(), s.y.size()));
      }
      if (!(s.width > 0.0) || !std::isfinite(s.width)) {
        throw std::invalid_argument(fmt::format("line plot series \"{}\": width must be > 0", s.label));
      }
    }
  }
}

std::vector<detail::LegendEntry> legendEntries(const std::vector<Series>& series) {
  std::vector<detail::LegendEntry> entries;
  for (std::size_t i = 0; i < series.size(); ++i) {
    const Series& s = series[i];
    if (s.label.empty()) continue;
    entries.push_back({s.label, s.color.empty() ? detail::paletteColor(i) : s.color, s.dashed, s.width});
  }
  return entries;
}

// Where one panel goes and what its y axis shows.
struct Panel {
  double top = 0.0;  // of the whole panel, title band included
  PixelRect plot;
  AxisTicks y;
  bool is_bottom = false;
};

// Grid lines and tick marks at the ticks of both axes; tick labels on the y axis, and on
// the x axis of the bottom panel only (the panels above share it).
void drawGridAndTicks(SvgDocument& doc, const Panel& panel, const AxisTicks& x, const DataToPixel& to_pixel) {
  const PixelRect& plot = panel.plot;
  const Style grid{.stroke = kGridColor};
  const Style axis{.stroke = kAxisColor};
  for (const double v : x.values) {
    const double px = to_pixel(v, panel.y.lo).x();
    doc.line({px, plot.top}, {px, plot.bottom()}, grid);
    doc.line({px, plot.bottom()}, {px, plot.bottom() + kAxisTickLengthPx}, axis);
    if (panel.is_bottom) {
      doc.text({px, plot.bottom() + kAxisTickLengthPx + 13.0}, tickLabel(v, x.decimals),
               TextStyle{.size_px = kTickFontPx, .anchor = TextAnchor::kMiddle});
    }
  }
  for (const double v : panel.y.values) {
    const double py = to_pixel(x.lo, v).y();
    doc.line({plot.left, py}, {plot.right(), py}, grid);
    doc.line({plot.left - kAxisTickLengthPx, py}, {plot.left, py}, axis);
    doc.text({plot.left - kTickLabelGapPx, py + detail::baselineShift(kTickFontPx)}, tickLabel(v, panel.y.decimals),
             TextStyle{.size_px = kTickFontPx, .anchor = TextAnchor::kEnd});
  }
}

// Event markers inside the x range as dashed vertical lines, labelled at the top; the
// labels step down in three rows, so that nearby events stay readable.
void drawMarkers(SvgDocument& doc, const PixelRect& plot, const AxisTicks& x, const DataToPixel& to_pixel,
                 const std::vector<std::pair<double, std::string>>& markers) {
  for (std::size_t m = 0; m < markers.size(); ++m) {
    const auto& [at, label] = markers[m];
    if (at < x.lo || at > x.hi) continue;
    const double px = to_pixel(at, 0.0).x();
    doc.line({px, plot.top}, {px, plot.bottom()}, Style{.stroke = "#777777", .dash = "5 4"});
    const bool near_right = px > plot.left + 0.8 * plot.width;
    doc.text({near_right ? px - 4.0 : px + 4.0, plot.top + 12.0 + 13.0 * static_cast<double>(m % 3)}, label,
             TextStyle{.size_px = kTickFontPx, .color = "#555555", .anchor = near_right ? TextAnchor::kEnd : TextAnchor::kStart});
  }
}

void drawPanel(SvgDocument& doc, const Panel& panel, const AxisTicks& x, const std::vector<Series>& series,
               const LinePlotOptions& options) {
  const PixelRect& plot = panel.plot;
  const DataToPixel to_pixel{plot, x.lo, x.hi, panel.y.lo, panel.y.hi};
  if (!options.title.empty()) {
    doc.text({plot.left, panel.top + 18.0}, options.title, TextStyle{.size_px = kTitleFontPx, .bold = true});
  }
  drawGridAndTicks(doc, panel, x, to_pixel);
  drawMarkers(doc, plot, x, to_pixel, options.x_markers);
  // The clip path trims what the geometric clipping leaves: line width and caps at the frame.
  doc.beginGroup(doc.defineClipRect(plot));
  for (std::size_t i = 0; i < series.size(); ++i) {
    const Series& s = series[i];
    detail::drawRuns(doc, clippedRuns(s, to_pixel), s.color.empty() ? detail::paletteColor(i) : s.color, s.width, s.dashed);
  }
  doc.endGroup();
  doc.rect(plot, Style{.stroke = kAxisColor});
  if (!options.y_label.empty()) {
    doc.text({kOuterMarginPx + kLabelFontPx, plot.top + 0.5 * plot.height}, options.y_label,
             TextStyle{.size_px = kLabelFontPx, .anchor = TextAnchor::kMiddle, .rotate_deg = -90.0});
  }
  if (panel.is_bottom && !options.x_label.empty()) {
    doc.text({plot.left + 0.5 * plot.width, plot.bottom() + kTickLabelBandPx + kAxisLabelBandPx - 2.0}, options.x_label,
             TextStyle{.size_px = kLabelFontPx, .anchor = TextAnchor::kMiddle});
  }
  detail::drawLegend(doc, legendEntries(series), {plot.right() + kLegendGapPx, plot.top});
}

// The vertical layout of the panels from the top of the figure down, with each panel's y
// axis (the plot height decides how many ticks fit); returns the figure height.
double layoutVertically(const std::vector<std::vector<Series>>& panels, const std::vector<LinePlotOptions>& options, double top,
                        std::vector<Panel>* layout) {
  layout->resize(panels.size());
  for (std::size_t p = 0; p < panels.size(); ++p) {
    const LinePlotOptions& o = options[p];
    Panel& panel = (*layout)[p];
    panel.top = top;
    panel.is_bottom = p + 1 == panels.size();
    const double band_top = o.title.empty() ? kPanelTopGapPx : kPanelTitleBandPx;
    const double band_bottom = !panel.is_bottom ? kPanelBottomGapPx
                                                : kTickLabelBandPx + (o.x_label.empty() ? kPanelBottomGapPx : kAxisLabelBandPx + 6.0);
    panel.plot.top = top + band_top;
    panel.plot.height = o.height_px - band_top - band_bottom;
    const int target = std::max(2, static_cast<int>(panel.plot.height / kPxPerYTick));
    if (o.y_range) {
      panel.y = ticksWithin(o.y_range->first, o.y_range->second, niceStep(o.y_range->second - o.y_range->first, target));
    } else {
      std::vector<double> values;
      appendDrawable(panels[p], false, &values);
      const auto range = finiteRange(values).value_or(std::pair{0.0, 0.0});
      panel.y = niceTicks(range.first, range.second, target);
    }
    top += o.height_px;
  }
  return top;
}

}  // namespace

bool LinePlotOptions::isValid(std::string* error) const {
  if (width_px < kMinWidthPx || width_px > kMaxFigureSizePx) {
    return common::reportInvalid(error, fmt::format("width_px must lie in [{}, {}]", kMinWidthPx, kMaxFigureSizePx));
  }
  if (height_px < kMinHeightPx || height_px > kMaxFigureSizePx) {
    return common::reportInvalid(error, fmt::format("height_px must lie in [{}, {}]", kMinHeightPx, kMaxFigureSizePx));
  }
  if (y_range && !(std::isfinite(y_range->first) && std::isfinite(y_range->second) && y_range->first < y_range->second)) {
    return common::reportInvalid(error, "y_range must be finite with lo < hi");
  }
  for (const auto& marker : x_markers) {
    if (!std::isfinite(marker.first)) return common::reportInvalid(error, fmt::format("x_markers \"{}\" must be finite", marker.second));
  }
  return true;
}

std::string linePlotSvg(const std::vector<Series>& series, const LinePlotOptions& options) {
  return stackedLinePlotsSvg({series}, {options});
}

std::string stackedLinePlotsSvg(const std::vector<std::vector<Series>>& panels, const std::vector<LinePlotOptions>& options,
                                const std::string& title) {
  checkInputs(panels, options);
  const double width = options.front().width_px;

  std::vector<Panel> layout;
  const double height = layoutVertically(panels, options, title.empty() ? 0.0 : kFigureTitleBandPx, &layout);

  // Horizontal layout: room for the widest y tick label and the widest legend, the same
  // for every panel so that the x axes line up. Whole pixels keep the frame crisp.
  double tick_label_width = 0.0;
  double legend_width = 0.0;
  bool any_y_label = false;
  for (std::size_t p = 0; p < panels.size(); ++p) {
    for (const double v : layout[p].y.values) {
      tick_label_width = std::max(tick_label_width, estimateTextWidth(tickLabel(v, layout[p].y.decimals), kTickFontPx));
    }
    legend_width = std::max(legend_width, detail::legendWidth(legendEntries(panels[p])));
    any_y_label = any_y_label || !options[p].y_label.empty();
  }
  const double left = std::ceil(kOuterMarginPx + (any_y_label ? kLabelFontPx + 8.0 : 0.0) + tick_label_width + kTickLabelGapPx);
  const double right = kRightMarginPx + (legend_width > 0.0 ? legend_width + kLegendGapPx : 0.0);
  // Long legend labels may run off the figure rather than squeeze the plot to nothing.
  const double plot_width = std::floor(std::max(width - left - right, 0.5 * width));
  for (Panel& panel : layout) {
    panel.plot.left = left;
    panel.plot.width = plot_width;
  }

  std::vector<double> x_values;
  for (const std::vector<Series>& panel : panels) appendDrawable(panel, true, &x_values);
  const auto x_data = finiteRange(x_values).value_or(std::pair{0.0, 0.0});
  const auto [x_lo, x_hi] = paddedRange(x_data.first, x_data.second);
  const AxisTicks x = ticksWithin(x_lo, x_hi, niceStep(x_hi - x_lo, std::max(2, static_cast<int>(plot_width / kPxPerXTick))));

  SvgDocument doc(width, height);
  doc.rect({0.0, 0.0, width, height}, Style{.fill = "#ffffff"});
  if (!title.empty()) doc.text({left, 20.0}, title, TextStyle{.size_px = kTitleFontPx + 1.0, .bold = true});
  for (std::size_t p = 0; p < panels.size(); ++p) drawPanel(doc, layout[p], x, panels[p], options[p]);
  return doc.str();
}

}  // namespace quadtrack::plot
