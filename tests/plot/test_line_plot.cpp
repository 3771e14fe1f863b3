#include <gtest/gtest.h>

#include <limits>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "plot/line_plot.hpp"
#include "support/numeric_constants.hpp"
#include "svg_checker.hpp"

namespace quadtrack::plot {
namespace {

using test::kNaN;

using test::expectWellFormed;
using test::number;
using test::pointsOf;
using test::XmlDocument;
using test::XmlElement;

// Coordinates are written to 0.1 px, so a read-back value is within half of that; the
// plot area itself lies on whole pixels and is read back exactly.
constexpr double kWrittenTolerancePx = 0.05 + 1e-9;

struct PlotArea {
  double left, top, width, height;
};

// The plot area of panel `index`: the rectangles of the clip paths, in order.
PlotArea plotArea(const XmlDocument& xml, std::size_t index = 0) {
  std::vector<const XmlElement*> clips;
  for (const XmlElement* rect : xml.all("rect")) {
    if (xml.inside(*rect, "clipPath")) clips.push_back(rect);
  }
  EXPECT_GT(clips.size(), index);
  const XmlElement& r = *clips.at(index);
  return {number(r, "x"), number(r, "y"), number(r, "width"), number(r, "height")};
}

// Lines and dots of the series: the elements inside the clipped groups.
std::vector<const XmlElement*> seriesElements(const XmlDocument& xml, const std::string& name) {
  std::vector<const XmlElement*> found;
  for (const XmlElement* e : xml.all(name)) {
    if (xml.inside(*e, "g")) found.push_back(e);
  }
  return found;
}

TEST(LinePlot, DataPointsMapToTheirPixels) {
  LinePlotOptions options;
  options.y_range = std::pair{0.0, 10.0};
  const XmlDocument xml = expectWellFormed(linePlotSvg({{"a", {0.0, 5.0, 10.0}, {0.0, 2.5, 10.0}}}, options));
  const PlotArea area = plotArea(xml);
  EXPECT_EQ(area.left, std::round(area.left));  // whole pixels: a crisp frame
  const auto lines = seriesElements(xml, "polyline");
  ASSERT_EQ(lines.size(), 1u);
  const std::vector<Eigen::Vector2d> points = pointsOf(*lines[0]);
  ASSERT_EQ(points.size(), 3u);
  // The x axis spans the data exactly; y spans the fixed range; y grows upward.
  const Eigen::Vector2d expected[] = {{area.left, area.top + area.height},
                                      {area.left + 0.5 * area.width, area.top + 0.75 * area.height},
                                      {area.left + area.width, area.top}};
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(points[i].x(), expected[i].x(), kWrittenTolerancePx) << i;
    EXPECT_NEAR(points[i].y(), expected[i].y(), kWrittenTolerancePx) << i;
  }
}

TEST(LinePlot, NaNBreaksTheLine) {
  const std::vector<Series> series = {{"gaps", {0, 1, 2, 3, 4, kNaN, 6, 7}, {0, 1, kNaN, 3, 4, 5, 6, 7}}};
  const XmlDocument xml = expectWellFormed(linePlotSvg(series, {}));
  const auto lines = seriesElements(xml, "polyline");
  ASSERT_EQ(lines.size(), 3u);  // [0, 1], [3, 4], [6, 7]: never a line to 0 or across a gap
  for (const XmlElement* line : lines) EXPECT_EQ(pointsOf(*line).size(), 2u);
  EXPECT_TRUE(seriesElements(xml, "circle").empty());
}

TEST(LinePlot, IsolatedSamplesAreDots) {
  const std::vector<Series> series = {{"", {0, 1, 2, 3, 4}, {0, kNaN, 2, kNaN, 4}}};
  const XmlDocument xml = expectWellFormed(linePlotSvg(series, {}));
  EXPECT_TRUE(seriesElements(xml, "polyline").empty());
  EXPECT_EQ(seriesElements(xml, "circle").size(), 3u);
}

TEST(LinePlot, FarOffValuesAreClippedToThePlotArea) {
  LinePlotOptions options;
  options.y_range = std::pair{0.0, 1.0};
  // Through the plot area from far below to far above, then in and out again, then two
  // swings between ±1e300 (each crosses the area as a sliver), then a sample isolated by gaps.
  const std::vector<Series> series = {
      {"wild", {0, 1, 2, 3, 4, 5, 6, 7, 8}, {-1e6, 1e6, 0.5, 1e300, -1e300, 1e300, kNaN, 0.25, kNaN}}};
  const XmlDocument xml = expectWellFormed(linePlotSvg(series, options));
  const PlotArea area = plotArea(xml);
  std::vector<Eigen::Vector2d> all;
  for (const XmlElement* line : seriesElements(xml, "polyline")) {
    for (const Eigen::Vector2d& p : pointsOf(*line)) all.push_back(p);
  }
  for (const XmlElement* dot : seriesElements(xml, "circle")) all.emplace_back(number(*dot, "cx"), number(*dot, "cy"));
  EXPECT_EQ(seriesElements(xml, "polyline").size(), 4u);
  EXPECT_EQ(seriesElements(xml, "circle").size(), 1u);
  for (const Eigen::Vector2d& p : all) {
    EXPECT_GE(p.x(), area.left - kWrittenTolerancePx);
    EXPECT_LE(p.x(), area.left + area.width + kWrittenTolerancePx);
    EXPECT_GE(p.y(), area.top - kWrittenTolerancePx);
    EXPECT_LE(p.y(), area.top + area.height + kWrittenTolerancePx);
  }
}

TEST(LinePlot, EmptySeriesGivesALegendOnly) {
  const XmlDocument xml = expectWellFormed(linePlotSvg({{"estimate", {}, {}}, {"truth", {}, {}}}, {}));
  EXPECT_TRUE(seriesElements(xml, "polyline").empty());
  std::set<std::string> texts;
  for (const XmlElement* t : xml.all("text")) texts.insert(t->text);
  EXPECT_TRUE(texts.count("estimate"));
  EXPECT_TRUE(texts.count("truth"));
}

TEST(LinePlot, DefaultColoursDiffer) {
  const std::vector<Series> series = {{"a", {0, 1}, {0, 1}}, {"b", {0, 1}, {1, 0}}, {"c", {0, 1}, {0.5, 0.5}, "#123456"}};
  const XmlDocument xml = expectWellFormed(linePlotSvg(series, {}));
  const auto lines = seriesElements(xml, "polyline");
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_NE(lines[0]->attributes.at("stroke"), lines[1]->attributes.at("stroke"));
  EXPECT_EQ(lines[2]->attributes.at("stroke"), "#123456");
}

TEST(LinePlot, MarkersInsideTheRange) {
  LinePlotOptions options;
  options.x_markers = {{5.0, "target lost"}, {50.0, "after the end"}};
  const XmlDocument xml = expectWellFormed(linePlotSvg({{"e", {0, 10}, {0, 1}}}, options));
  const PlotArea area = plotArea(xml);
  int dashed_lines = 0;
  for (const XmlElement* line : xml.all("line")) {
    if (!line->attributes.count("stroke-dasharray")) continue;
    ++dashed_lines;
    EXPECT_NEAR(number(*line, "x1"), area.left + 0.5 * area.width, kWrittenTolerancePx);
  }
  EXPECT_EQ(dashed_lines, 1);
  int labels = 0;
  for (const XmlElement* t : xml.all("text")) labels += t->text == "target lost" ? 1 : t->text == "after the end" ? 100 : 0;
  EXPECT_EQ(labels, 1);
}

TEST(LinePlot, TextIsEscaped) {
  LinePlotOptions options;
  options.title = "e < 0.1 & \"ok\"";
  options.y_label = "‖e_xy‖ [m]";
  const XmlDocument xml = expectWellFormed(linePlotSvg({{"<raw>", {0, 1}, {0, 1}}}, options));
  std::set<std::string> texts;
  for (const XmlElement* t : xml.all("text")) texts.insert(t->text);
  EXPECT_TRUE(texts.count(options.title));
  EXPECT_TRUE(texts.count(options.y_label));
  EXPECT_TRUE(texts.count("<raw>"));
}

TEST(LinePlot, AllNaNStillWellFormed) {
  const XmlDocument xml = expectWellFormed(linePlotSvg({{"none", {kNaN, kNaN}, {kNaN, 1.0}}}, {}));
  EXPECT_TRUE(seriesElements(xml, "polyline").empty());
}

TEST(LinePlotOptions, Validation) {
  std::string error;
  EXPECT_TRUE(LinePlotOptions{}.isValid(&error));
  LinePlotOptions narrow;
  narrow.width_px = 10;
  EXPECT_FALSE(narrow.isValid(&error));
  EXPECT_NE(error.find("width_px"), std::string::npos);
  LinePlotOptions range;
  range.y_range = std::pair{1.0, 1.0};
  EXPECT_FALSE(range.isValid(&error));
  EXPECT_NE(error.find("y_range"), std::string::npos);
  LinePlotOptions marker;
  marker.x_markers = {{kNaN, "when"}};
  EXPECT_FALSE(marker.isValid(&error));
  EXPECT_NE(error.find("x_markers"), std::string::npos);
  EXPECT_FALSE(marker.isValid(nullptr));

  EXPECT_THROW(linePlotSvg({}, narrow), std::invalid_argument);
  EXPECT_THROW(linePlotSvg({{"short", {0, 1, 2}, {0, 1}}}, {}), std::invalid_argument);
  EXPECT_THROW(linePlotSvg({{"thin", {0, 1}, {0, 1}, "", false, 0.0}}, {}), std::invalid_argument);
}

TEST(StackedLinePlots, PanelsShareTheXAxis) {
  std::vector<std::vector<Series>> panels;
  std::vector<LinePlotOptions> options;
  for (int axis = 0; axis < 3; ++axis) {
    const double scale = axis == 0 ? 1000.0 : 1.0;  // wider y tick labels in one panel
    panels.push_back({{"desired", {0, 10, 20}, {0, scale, 0}, "", true}, {"flown", {5, 25}, {scale, 0}}});
    LinePlotOptions o;
    o.y_label = std::string(1, "xyz"[axis]) + " [m]";
    o.x_label = "t [s]";
    o.height_px = 220;
    options.push_back(o);
  }
  const XmlDocument xml = expectWellFormed(stackedLinePlotsSvg(panels, options, "desired and flown"));
  EXPECT_EQ(xml.elements.front().attributes.at("height"), "690");  // 3 × 220 + the title band
  const PlotArea top = plotArea(xml, 0);
  for (std::size_t p = 1; p < 3; ++p) {
    const PlotArea area = plotArea(xml, p);
    EXPECT_EQ(area.left, top.left);
    EXPECT_EQ(area.width, top.width);
    EXPECT_GT(area.top, top.top);
  }
  int x_labels = 0;
  int zero_ticks = 0;  // 0 is labelled on the x axis once (bottom panel only) and on each y axis
  for (const XmlElement* t : xml.all("text")) {
    x_labels += t->text == "t [s]";
    zero_ticks += t->text == "0" || t->text == "0.0";
  }
  EXPECT_EQ(x_labels, 1);
  EXPECT_EQ(zero_ticks, 4);
  // The x axis spans all panels' data, [0, 25]: t = 25 is the right edge in every panel.
  const auto lines = seriesElements(xml, "polyline");
  ASSERT_EQ(lines.size(), 6u);
  EXPECT_NEAR(pointsOf(*lines[1]).back().x(), top.left + top.width, kWrittenTolerancePx);
  EXPECT_NEAR(pointsOf(*lines[0]).back().x(), top.left + 0.8 * top.width, kWrittenTolerancePx);

  EXPECT_THROW(stackedLinePlotsSvg({}, {}), std::invalid_argument);
  EXPECT_THROW(stackedLinePlotsSvg(panels, {options[0]}), std::invalid_argument);
  options[1].width_px = 600;
  EXPECT_THROW(stackedLinePlotsSvg(panels, options), std::invalid_argument);
}

}  // namespace
}  // namespace quadtrack::plot
