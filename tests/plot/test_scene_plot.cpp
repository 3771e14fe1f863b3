#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "plot/scene_plot.hpp"
#include "support/numeric_constants.hpp"
#include "svg_checker.hpp"

namespace quadtrack::plot {
namespace {

using test::kNaN;

using test::expectWellFormed;
using test::pointsOf;
using test::XmlDocument;
using test::XmlElement;

const Eigen::Vector3d kSceneMin(0.0, -3.0, 0.0);
const Eigen::Vector3d kSceneMax(10.0, 3.0, 2.5);
const PixelRect kView{64.0, 32.0, 600.0, 480.0};

// Rounding of sin/cos and of the products: relative 1e-12 of the view size is ample.
constexpr double kProjectionTolerancePx = 1e-9;

// Which box a face belongs to, by its fill: the test boxes are pure red and pure blue,
// and shading scales the channels.
char boxOf(const XmlElement& polygon) {
  const std::string fill = polygon.attributes.at("fill");
  const long rgb = std::stol(fill.substr(1), nullptr, 16);
  const long red = rgb >> 16;
  const long blue = rgb & 0xff;
  return red > 0 && blue == 0 ? 'r' : blue > 0 && red == 0 ? 'b' : '?';
}

std::string faceOwners(const XmlDocument& xml) {
  std::string owners;
  for (const XmlElement* polygon : xml.all("polygon")) owners += boxOf(*polygon);
  return owners;
}

TEST(SceneProjection, SceneCentreMapsToViewCentre) {
  for (const auto& [azimuth, elevation] : {std::pair{-60.0, 30.0}, {0.0, 90.0}, {45.0, 0.0}, {170.0, 60.0}}) {
    const SceneProjection projection(kSceneMin, kSceneMax, kView, azimuth, elevation);
    const Eigen::Vector2d center = projection.toPixel(0.5 * (kSceneMin + kSceneMax));
    EXPECT_NEAR(center.x(), kView.center().x(), kProjectionTolerancePx);
    EXPECT_NEAR(center.y(), kView.center().y(), kProjectionTolerancePx);
    // The scene fits the view and fills it along one direction.
    Eigen::Vector2d lo = Eigen::Vector2d::Constant(1e9);
    Eigen::Vector2d hi = -lo;
    for (int corner = 0; corner < 8; ++corner) {
      const Eigen::Vector3d p((corner & 1) ? kSceneMax.x() : kSceneMin.x(), (corner & 2) ? kSceneMax.y() : kSceneMin.y(),
                              (corner & 4) ? kSceneMax.z() : kSceneMin.z());
      lo = lo.cwiseMin(projection.toPixel(p));
      hi = hi.cwiseMax(projection.toPixel(p));
    }
    EXPECT_GE(lo.x(), kView.left - kProjectionTolerancePx);
    EXPECT_LE(hi.x(), kView.right() + kProjectionTolerancePx);
    EXPECT_GE(lo.y(), kView.top - kProjectionTolerancePx);
    EXPECT_LE(hi.y(), kView.bottom() + kProjectionTolerancePx);
    const bool fills_width = std::abs((hi.x() - lo.x()) - kView.width) < kProjectionTolerancePx;
    const bool fills_height = std::abs((hi.y() - lo.y()) - kView.height) < kProjectionTolerancePx;
    EXPECT_TRUE(fills_width || fills_height) << azimuth << " " << elevation;
  }
}

TEST(SceneProjection, TopViewIsAPlanWithXRightAndYUp) {
  const SceneProjection projection(kSceneMin, kSceneMax, kView, 0.0, 90.0);
  const Eigen::Vector3d c = 0.5 * (kSceneMin + kSceneMax);
  const double s = projection.scale();
  EXPECT_DOUBLE_EQ(s, 60.0);  // min(600 / 10, 480 / 6) px per metre: the width is filled
  const Eigen::Vector2d dx = projection.toPixel(c + Eigen::Vector3d::UnitX()) - projection.toPixel(c);
  const Eigen::Vector2d dy = projection.toPixel(c + Eigen::Vector3d::UnitY()) - projection.toPixel(c);
  const Eigen::Vector2d dz = projection.toPixel(c + Eigen::Vector3d::UnitZ()) - projection.toPixel(c);
  EXPECT_NEAR(dx.x(), s, kProjectionTolerancePx);
  EXPECT_NEAR(dx.y(), 0.0, kProjectionTolerancePx);
  EXPECT_NEAR(dy.x(), 0.0, kProjectionTolerancePx);
  EXPECT_NEAR(dy.y(), -s, kProjectionTolerancePx);  // pixel y grows downward
  EXPECT_NEAR(dz.norm(), 0.0, kProjectionTolerancePx);  // height does not move a point in the plan
  EXPECT_TRUE(projection.towardViewer().isApprox(Eigen::Vector3d::UnitZ()));
}

TEST(SceneProjection, DefaultViewLooksFromMinusXMinusY) {
  const SceneProjection projection(kSceneMin, kSceneMax, kView, -60.0, 30.0);
  const double c30 = std::cos(std::numbers::pi / 6.0);
  // azimuth -60: viewer direction (sin az cos el, -cos az cos el, sin el).
  EXPECT_TRUE(projection.towardViewer().isApprox(Eigen::Vector3d(-std::sin(std::numbers::pi / 3.0) * c30, -0.5 * c30, 0.5)));
  EXPECT_GT(projection.depth({0, -3, 0}), projection.depth({10, 3, 0}));
  // z is drawn straight up.
  const Eigen::Vector2d dz = projection.toPixel({5, 0, 1}) - projection.toPixel({5, 0, 0});
  EXPECT_NEAR(dz.x(), 0.0, kProjectionTolerancePx);
  EXPECT_LT(dz.y(), 0.0);
}

TEST(ScenePlot, NearBoxFacesArePaintedAfterFarBoxFaces) {
  const Box3 far{{5, 0, 0}, {6, 1, 1}, "#ff0000", 1.0};
  const Box3 near{{0, 0, 0}, {1, 1, 1}, "#0000ff", 1.0};
  // Three faces of each box face the viewer (-x, -y and top); input order does not matter.
  EXPECT_EQ(faceOwners(expectWellFormed(scenePlotSvg({}, {near, far}, {}))), "rrrbbb");
  EXPECT_EQ(faceOwners(expectWellFormed(scenePlotSvg({}, {far, near}, {}))), "rrrbbb");
}

TEST(ScenePlot, SmallBoxInFrontOfALongWall) {
  // A wall along x behind (at larger y than) a small box near its far end. The wall's
  // centre is nearer the viewer than the box's centre, so sorting by centre depth would
  // paint the wall over the box; the separating plane y = 1.5 says the box is in front.
  const Box3 wall{{0, 2, 0}, {10, 2.2, 2}, "#0000ff", 1.0};
  const Box3 box{{8, 0, 0}, {9, 1, 1}, "#ff0000", 1.0};
  const SceneProjection projection(kSceneMin, kSceneMax, kView, -60.0, 30.0);
  ASSERT_GT(projection.depth(0.5 * (wall.min + wall.max)), projection.depth(0.5 * (box.min + box.max)));
  EXPECT_EQ(faceOwners(expectWellFormed(scenePlotSvg({}, {box, wall}, {}))), "bbbrrr");
}

TEST(ScenePlot, FacesAreShadedByOrientation) {
  const XmlDocument xml = expectWellFormed(scenePlotSvg({}, {{{0, 0, 0}, {1, 1, 1}, "#808080", 0.5}}, {}));
  std::set<std::string> fills;
  for (const XmlElement* polygon : xml.all("polygon")) {
    fills.insert(polygon->attributes.at("fill"));
    EXPECT_EQ(polygon->attributes.at("opacity"), "0.5");
  }
  EXPECT_EQ(fills.size(), 3u);
  EXPECT_TRUE(fills.count("#808080"));  // the top face, lit from above
}

TEST(ScenePlot, TopViewShowsTopFacesInPlanPosition) {
  ScenePlotOptions options;
  options.azimuth_deg = 0.0;
  options.elevation_deg = 90.0;
  const Box3 a{{0, 0, 0}, {1, 1, 2}, "#ff0000", 1.0};
  const Box3 b{{4, 3, 0}, {5, 4, 1}, "#0000ff", 1.0};
  const XmlDocument xml = expectWellFormed(scenePlotSvg({}, {a, b}, options));
  const auto polygons = xml.all("polygon");
  ASSERT_EQ(polygons.size(), 2u);  // only the top faces face the viewer
  std::vector<Eigen::Vector2d> centers;
  for (const XmlElement* polygon : polygons) {
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    for (const Eigen::Vector2d& p : pointsOf(*polygon)) sum += p;
    centers.push_back(sum / 4.0);
  }
  const Eigen::Vector2d red = boxOf(*polygons[0]) == 'r' ? centers[0] : centers[1];
  const Eigen::Vector2d blue = boxOf(*polygons[0]) == 'r' ? centers[1] : centers[0];
  EXPECT_GT(blue.x(), red.x());  // larger x to the right
  EXPECT_LT(blue.y(), red.y());  // larger y upward
  // Same metres, same pixels, on both axes: 4 m in x and 3 m in y apart.
  // Each centre is the mean of four points written to 0.1 px: off by at most 0.05 px.
  EXPECT_NEAR((blue.x() - red.x()) / 4.0, (red.y() - blue.y()) / 3.0, 0.1 / 4.0 + 0.1 / 3.0);
}

TEST(ScenePlot, PolylinesBreakAtNaNAndGoOnTop) {
  const std::vector<Polyline3> lines = {
      {"UAV", {{0, 0, 1}, {1, 0, 1}, {kNaN, 0, 1}, {2, 0, 1}, {3, 1, 1}}, "", false, 2.0},
      {"target", {{0, 0, 0.2}, {3, 1, 0.2}}, "#d55e00", true, 1.5},
  };
  const std::string svg = scenePlotSvg(lines, {{{1, -1, 0}, {1.3, 2, 2}, "", 0.8}}, {});
  const XmlDocument xml = expectWellFormed(svg);
  const auto polylines = xml.all("polyline");
  ASSERT_EQ(polylines.size(), 3u);
  EXPECT_EQ(pointsOf(*polylines[0]).size(), 2u);
  EXPECT_EQ(pointsOf(*polylines[1]).size(), 2u);
  EXPECT_TRUE(polylines[2]->attributes.count("stroke-dasharray"));
  EXPECT_LT(svg.rfind("<polygon"), svg.find("<polyline"));  // boxes first
  std::set<std::string> texts;
  for (const XmlElement* t : xml.all("text")) texts.insert(t->text);
  for (const char* expected : {"UAV", "target", "x [m]", "y [m]", "z [m]"}) EXPECT_TRUE(texts.count(expected)) << expected;
}

TEST(ScenePlot, EmptySceneIsWellFormed) {
  ScenePlotOptions options;
  options.title = "nothing <yet>";
  expectWellFormed(scenePlotSvg({}, {}, options));
  expectWellFormed(scenePlotSvg({{"lost", {{kNaN, kNaN, kNaN}}, "", false, 1.5}}, {}, options));
}

TEST(ScenePlotOptions, Validation) {
  std::string error;
  EXPECT_TRUE(ScenePlotOptions{}.isValid(&error));
  ScenePlotOptions below;
  below.elevation_deg = -10.0;
  EXPECT_FALSE(below.isValid(&error));
  EXPECT_NE(error.find("elevation_deg"), std::string::npos);
  ScenePlotOptions small;
  small.height_px = 50;
  EXPECT_FALSE(small.isValid(&error));
  EXPECT_NE(error.find("height_px"), std::string::npos);

  EXPECT_THROW(scenePlotSvg({}, {}, below), std::invalid_argument);
  EXPECT_THROW(scenePlotSvg({}, {{{1, 0, 0}, {0, 1, 1}, "", 1.0}}, {}), std::invalid_argument);      // min > max
  EXPECT_THROW(scenePlotSvg({}, {{{0, 0, 0}, {1, 1, 1}, "red", 1.0}}, {}), std::invalid_argument);   // not #rrggbb
  EXPECT_THROW(scenePlotSvg({}, {{{0, 0, 0}, {1, 1, 1}, "", 1.5}}, {}), std::invalid_argument);      // opacity
  EXPECT_THROW(scenePlotSvg({{"", {}, "", false, -1.0}}, {}, {}), std::invalid_argument);            // width
}

}  // namespace
}  // namespace quadtrack::plot
