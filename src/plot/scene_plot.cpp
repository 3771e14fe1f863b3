#include "plot/scene_plot.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <stdexcept>
#include <tuple>

#include <Eigen/Geometry>
#include <fmt/format.h>

#include "common/validation.hpp"
#include "plot/axis_ticks.hpp"
#include "plot/figure_parts.hpp"

namespace quadtrack::plot {
namespace {

using detail::kAxisColor;
using detail::kGridColor;
using detail::kLabelFontPx;
using detail::kTickFontPx;
using detail::kLegendGapPx;
using detail::kMaxFigureSizePx;
using detail::kTitleFontPx;

constexpr int kMinSizePx = 200;
constexpr double kMarginPx = 64.0;  // around the scene, for the tick labels and axis names
constexpr double kTitleBandPx = 30.0;
constexpr double kSceneTickLengthPx = 5.0;
constexpr double kTickLabelOffsetPx = 12.0;
constexpr double kMinLabelSpacingPx = 30.0;  // closer tick labels are thinned out
constexpr const char* kDefaultBoxColor = "#9e9e9e";
constexpr const char* kOutlineColor = "#c4c4c4";

struct Rgb {
  double r, g, b;  // [0, 255]
};

// "#rrggbb" or "#rgb"; nullopt for anything else.
std::optional<Rgb> parseHexColor(const std::string& text) {
  if (text.empty() || text.front() != '#' || (text.size() != 4 && text.size() != 7)) return std::nullopt;
  std::array<int, 6> digits{};
  for (std::size_t i = 1; i < text.size(); ++i) {
    const char c = static_cast<char>(std::tolower(static_cast<unsigned char>(text[i])));
    if (c >= '0' && c <= '9') {
      digits[i - 1] = c - '0';
    } else if (c >= 'a' && c <= 'f') {
      digits[i - 1] = c - 'a' + 10;
    } else {
      return std::nullopt;
    }
  }
  if (text.size() == 4) return Rgb{17.0 * digits[0], 17.0 * digits[1], 17.0 * digits[2]};
  return Rgb{16.0 * digits[0] + digits[1], 16.0 * digits[2] + digits[3], 16.0 * digits[4] + digits[5]};
}

std::string shaded(const Rgb& color, double factor) {
  const auto channel = [factor](double c) { return static_cast<int>(std::lround(std::clamp(c * factor, 0.0, 255.0))); };
  return fmt::format("#{:02x}{:02x}{:02x}", channel(color.r), channel(color.g), channel(color.b));
}

// Brightness of a face by the axis of its normal: lit from above, the two side directions
// darker by different amounts, so that the faces of a box tell apart without a light model.
double faceShade(int axis) {
  constexpr std::array<double, 3> kShade = {0.80, 0.64, 1.0};
  return kShade[static_cast<std::size_t>(axis)];
}

void checkInputs(const std::vector<Polyline3>& polylines, const std::vector<Box3>& boxes, const ScenePlotOptions& options) {
  std::string error;
  if (!options.isValid(&error)) throw std::invalid_argument("scene plot: " + error);
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    const Box3& box = boxes[i];
    if (!box.min.allFinite() || !box.max.allFinite() || (box.min.array() > box.max.array()).any()) {
      throw std::invalid_argument(fmt::format("scene plot box {}: min and max must be finite with min <= max", i));
    }
    if (!(box.opacity >= 0.0 && box.opacity <= 1.0)) {
      throw std::invalid_argument(fmt::format("scene plot box {}: opacity must lie in [0, 1]", i));
    }
    if (!box.color.empty() && !parseHexColor(box.color)) {
      throw std::invalid_argument(fmt::format("scene plot box {}: color \"{}\" must be #rrggbb or #rgb", i, box.color));
    }
  }
  for (const Polyline3& polyline : polylines) {
    if (!(polyline.width > 0.0) || !std::isfinite(polyline.width)) {
      throw std::invalid_argument(fmt::format("scene plot polyline \"{}\": width must be > 0", polyline.label));
    }
  }
}

// The world box the figure shows: all boxes and finite polyline points, z = 0 included,
// each axis widened where it is degenerate.
std::pair<Eigen::Vector3d, Eigen::Vector3d> sceneBounds(const std::vector<Polyline3>& polylines, const std::vector<Box3>& boxes) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (const Box3& box : boxes) {
    lo = lo.cwiseMin(box.min);
    hi = hi.cwiseMax(box.max);
  }
  for (const Polyline3& polyline : polylines) {
    for (const Eigen::Vector3d& p : polyline.points_world) {
      if (!p.allFinite()) continue;
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  }
  if (!lo.allFinite()) return {Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones()};
  lo.z() = std::min(lo.z(), 0.0);
  hi.z() = std::max(hi.z(), 0.0);
  for (int k = 0; k < 3; ++k) std::tie(lo[k], hi[k]) = paddedRange(lo[k], hi[k]);
  return {lo, hi};
}

// True when box a must be painted before box b: a plane of constant coordinate separates
// them and b lies on the viewer's side of it. Axes seen edge-on (no component toward the
// viewer) do not order anything: boxes separated only along them do not overlap on screen.
bool paintsBefore(const Box3& a, const Box3& b, const Eigen::Vector3d& toward_viewer) {
  for (int k = 0; k < 3; ++k) {
    if (std::abs(toward_viewer[k]) < 1e-12) continue;
    if (a.max[k] <= b.min[k]) return toward_viewer[k] > 0.0;
    if (b.max[k] <= a.min[k]) return toward_viewer[k] < 0.0;
  }
  return false;
}

// Painter's order of the boxes, far to near. Sorting faces (or boxes) by the depth of
// their centres fails for a long wall behind a small box near one of its ends; instead a
// box is painted before every box it lies behind (separating planes, among the pairs that
// overlap on screen), the farthest centre first among those free to go. Intersecting
// boxes, and the cycles axis-aligned boxes can form, fall back to centre depth.
std::vector<std::size_t> paintOrder(const std::vector<Box3>& boxes, const SceneProjection& projection) {
  const std::size_t n = boxes.size();
  std::vector<Eigen::Vector2d> screen_min(n), screen_max(n);
  std::vector<double> center_depth(n);
  for (std::size_t i = 0; i < n; ++i) {
    screen_min[i] = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
    screen_max[i] = -screen_min[i];
    for (int corner = 0; corner < 8; ++corner) {
      const Eigen::Vector3d p((corner & 1) ? boxes[i].max.x() : boxes[i].min.x(), (corner & 2) ? boxes[i].max.y() : boxes[i].min.y(),
                              (corner & 4) ? boxes[i].max.z() : boxes[i].min.z());
      screen_min[i] = screen_min[i].cwiseMin(projection.toPixel(p));
      screen_max[i] = screen_max[i].cwiseMax(projection.toPixel(p));
    }
    center_depth[i] = projection.depth(0.5 * (boxes[i].min + boxes[i].max));
  }
  std::vector<std::vector<std::size_t>> later(n);  // later[i]: boxes to paint after box i
  std::vector<int> pending(n, 0);                  // boxes still to paint before box i
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      const bool overlap = (screen_min[i].array() < screen_max[j].array()).all() && (screen_min[j].array() < screen_max[i].array()).all();
      if (!overlap) continue;
      if (paintsBefore(boxes[i], boxes[j], projection.towardViewer())) {
        later[i].push_back(j);
        ++pending[j];
      } else if (paintsBefore(boxes[j], boxes[i], projection.towardViewer())) {
        later[j].push_back(i);
        ++pending[i];
      }
    }
  }
  // Boxes free to go before blocked ones (blocked ones only on a cycle), farthest first.
  const auto key = [&](std::size_t k) { return std::pair(pending[k] > 0, center_depth[k]); };
  std::vector<std::size_t> order;
  std::vector<bool> painted(n, false);
  while (order.size() < n) {
    std::optional<std::size_t> next;
    for (std::size_t i = 0; i < n; ++i) {
      if (!painted[i] && (!next || key(i) < key(*next))) next = i;
    }
    painted[*next] = true;
    order.push_back(*next);
    for (const std::size_t j : later[*next]) --pending[j];
  }
  return order;
}

// The faces of a box that face the viewer, shaded by orientation, edges in a darker tone.
void drawBox(SvgDocument& doc, const Box3& box, const SceneProjection& projection) {
  const Rgb color = *parseHexColor(box.color.empty() ? kDefaultBoxColor : box.color);
  for (int axis = 0; axis < 3; ++axis) {
    for (const double sign : {-1.0, 1.0}) {
      if (sign * projection.towardViewer()[axis] <= 1e-9) continue;  // faces away, or seen edge-on
      const int i = (axis + 1) % 3;
      const int j = (axis + 2) % 3;
      std::vector<Eigen::Vector2d> corners;
      for (const auto& [ci, cj] : {std::pair{0, 0}, {1, 0}, {1, 1}, {0, 1}}) {
        Eigen::Vector3d p;
        p[axis] = sign > 0.0 ? box.max[axis] : box.min[axis];
        p[i] = ci ? box.max[i] : box.min[i];
        p[j] = cj ? box.max[j] : box.min[j];
        corners.push_back(projection.toPixel(p));
      }
      doc.polygon(corners, Style{.stroke = shaded(color, 0.55),
                                 .fill = shaded(color, faceShade(axis)),
                                 .stroke_width = 0.8,
                                 .opacity = box.opacity});
    }
  }
}

// The unit screen direction of a world direction; straight down when it points at the viewer.
Eigen::Vector2d screenDirection(const SceneProjection& projection, const Eigen::Vector3d& at, const Eigen::Vector3d& direction) {
  const Eigen::Vector2d d = projection.toPixel(at + direction) - projection.toPixel(at);
  return d.norm() > 1e-6 * projection.scale() ? Eigen::Vector2d(d.normalized()) : Eigen::Vector2d(0.0, 1.0);
}

// Tick marks, tick labels and the axis name along one edge of the scene box; edge_point
// is any point of the edge (its coordinate `axis` is replaced by the tick values) and
// outward the unit screen direction the labels go. Labels closer than
// kMinLabelSpacingPx are thinned out; an axis seen end-on gets none. skip_first leaves
// out the first label where another axis labels the same corner.
void drawEdgeLabels(SvgDocument& doc, const SceneProjection& projection, const AxisTicks& ticks, int axis,
                    const Eigen::Vector3d& edge_point, const Eigen::Vector2d& outward, const std::string& name, bool skip_first) {
  const auto at = [&](double v) {
    Eigen::Vector3d p = edge_point;
    p[axis] = v;
    return projection.toPixel(p);
  };
  const Eigen::Vector2d along = at(ticks.hi) - at(ticks.lo);
  if (along.norm() < kMinLabelSpacingPx || ticks.values.empty()) return;
  const double spacing = ticks.step.value() / (ticks.hi - ticks.lo) * along.norm();
  const auto stride = static_cast<std::size_t>(std::max(1.0, std::ceil(kMinLabelSpacingPx / spacing)));
  const bool sideways = std::abs(outward.x()) > 0.5;
  const TextAnchor anchor = !sideways ? TextAnchor::kMiddle : outward.x() > 0.0 ? TextAnchor::kStart : TextAnchor::kEnd;
  double widest = 0.0;
  for (std::size_t t = skip_first ? stride : 0; t < ticks.values.size(); t += stride) {
    const Eigen::Vector2d p = at(ticks.values[t]);
    const std::string label = tickLabel(ticks.values[t], ticks.decimals);
    widest = std::max(widest, estimateTextWidth(label, kTickFontPx));
    doc.line(p, p + kSceneTickLengthPx * outward, Style{.stroke = kAxisColor});
    const Eigen::Vector2d text_at = p + kTickLabelOffsetPx * outward;
    doc.text({text_at.x(), text_at.y() + detail::baselineShift(kTickFontPx)}, label,
             TextStyle{.size_px = kTickFontPx, .anchor = anchor});
  }
  // The name of the axis: beside a steep edge (z, or y in the plan) it is turned to run
  // along it, past the labels' width (turned text stands 0.8 of its size on one side of
  // its position, 0.2 on the other); otherwise it goes one line below the labels at the
  // middle of the edge (floor edges nearer the viewer have their labels below them).
  const bool steep = sideways && std::abs(along.y()) > std::abs(along.x());
  const Eigen::Vector2d labels_at = at(0.5 * (ticks.lo + ticks.hi)) + kTickLabelOffsetPx * outward;
  if (steep) {
    const double side = outward.x() > 0.0 ? 1.0 : -1.0;
    const double clearance = widest + 8.0 + (side > 0.0 ? 0.8 : 0.2) * kLabelFontPx;
    doc.text({labels_at.x() + side * clearance, labels_at.y()}, name,
             TextStyle{.size_px = kLabelFontPx, .anchor = TextAnchor::kMiddle, .rotate_deg = -90.0});
  } else {
    const double centre = anchor == TextAnchor::kStart ? 0.5 * widest : anchor == TextAnchor::kEnd ? -0.5 * widest : 0.0;
    doc.text({labels_at.x() + centre, labels_at.y() + kTickFontPx + 8.0 + detail::baselineShift(kLabelFontPx)}, name,
             TextStyle{.size_px = kLabelFontPx, .anchor = TextAnchor::kMiddle});
  }
}

// The floor grid (at the scene's lowest z) and the twelve edges of the scene box, under
// everything else.
void drawFloorAndOutline(SvgDocument& doc, const SceneProjection& projection, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                         const TickStep& floor_step) {
  const auto px = [&](double x, double y, double z) { return projection.toPixel(Eigen::Vector3d(x, y, z)); };
  const Style grid{.stroke = kGridColor};
  for (const double v : ticksWithin(lo.x(), hi.x(), floor_step).values) doc.line(px(v, lo.y(), lo.z()), px(v, hi.y(), lo.z()), grid);
  for (const double v : ticksWithin(lo.y(), hi.y(), floor_step).values) doc.line(px(lo.x(), v, lo.z()), px(hi.x(), v, lo.z()), grid);
  const Style outline{.stroke = kOutlineColor};
  for (int axis = 0; axis < 3; ++axis) {
    const int i = (axis + 1) % 3;
    const int j = (axis + 2) % 3;
    for (int corner = 0; corner < 4; ++corner) {
      Eigen::Vector3d a;
      a[axis] = lo[axis];
      a[i] = (corner & 1) ? hi[i] : lo[i];
      a[j] = (corner & 2) ? hi[j] : lo[j];
      Eigen::Vector3d b = a;
      b[axis] = hi[axis];
      doc.line(projection.toPixel(a), projection.toPixel(b), outline);
    }
  }
}

// Ticks and names of the three axes: x and y on the floor edges nearer the viewer (the
// lower-y and lower-x edges on a tie, as in the plan, where they are the bottom and the
// left), z on the vertical edge farthest to the right (the nearer one on a tie).
void drawAxes(SvgDocument& doc, const SceneProjection& projection, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
              const TickStep& floor_step) {
  const Eigen::Vector3d& toward_viewer = projection.towardViewer();
  const bool x_edge_at_hi = toward_viewer.y() > 1e-9;
  const bool y_edge_at_hi = toward_viewer.x() > 1e-9;
  const Eigen::Vector3d x_edge(lo.x(), x_edge_at_hi ? hi.y() : lo.y(), lo.z());
  const Eigen::Vector3d y_edge(y_edge_at_hi ? hi.x() : lo.x(), lo.y(), lo.z());
  drawEdgeLabels(doc, projection, ticksWithin(lo.x(), hi.x(), floor_step), 0, x_edge,
                 screenDirection(projection, x_edge, Eigen::Vector3d(0.0, x_edge_at_hi ? 1.0 : -1.0, 0.0)), "x [m]", false);
  drawEdgeLabels(doc, projection, ticksWithin(lo.y(), hi.y(), floor_step), 1, y_edge,
                 screenDirection(projection, y_edge, Eigen::Vector3d(y_edge_at_hi ? 1.0 : -1.0, 0.0, 0.0)), "y [m]", false);
  Eigen::Vector3d z_edge = lo;
  for (const double cx : {lo.x(), hi.x()}) {
    for (const double cy : {lo.y(), hi.y()}) {
      const Eigen::Vector3d corner(cx, cy, lo.z());
      const double gain = projection.toPixel(corner).x() - projection.toPixel(z_edge).x();
      if (gain > 1e-9 || (gain > -1e-9 && projection.depth(corner) > projection.depth(z_edge))) z_edge = corner;
    }
  }
  // The floor label of a shared corner would overlap the first z label.
  const bool corner_labelled = z_edge.y() == x_edge.y() || z_edge.x() == y_edge.x();
  drawEdgeLabels(doc, projection, ticksWithin(lo.z(), hi.z(), niceStep(hi.z() - lo.z(), 4)), 2, z_edge, Eigen::Vector2d(1.0, 0.0),
                 "z [m]", corner_labelled);
}

// A polyline in pixels, broken at its non-finite points; index picks the default colour.
void drawPolyline(SvgDocument& doc, const SceneProjection& projection, const Polyline3& polyline, std::size_t index) {
  std::vector<std::vector<Eigen::Vector2d>> runs(1);
  for (const Eigen::Vector3d& p : polyline.points_world) {
    if (p.allFinite()) {
      runs.back().push_back(projection.toPixel(p));
    } else if (!runs.back().empty()) {
      runs.emplace_back();
    }
  }
  detail::drawRuns(doc, runs, polyline.color.empty() ? detail::paletteColor(index) : polyline.color, polyline.width, polyline.dashed);
}

}  // namespace

bool ScenePlotOptions::isValid(std::string* error) const {
  if (width_px < kMinSizePx || width_px > kMaxFigureSizePx) {
    return common::reportInvalid(error, fmt::format("width_px must lie in [{}, {}]", kMinSizePx, kMaxFigureSizePx));
  }
  if (height_px < kMinSizePx || height_px > kMaxFigureSizePx) {
    return common::reportInvalid(error, fmt::format("height_px must lie in [{}, {}]", kMinSizePx, kMaxFigureSizePx));
  }
  if (!std::isfinite(azimuth_deg)) return common::reportInvalid(error, "azimuth_deg must be finite");
  if (!(elevation_deg >= 0.0 && elevation_deg <= 90.0)) return common::reportInvalid(error, "elevation_deg must lie in [0, 90]");
  return true;
}

SceneProjection::SceneProjection(const Eigen::Vector3d& scene_min, const Eigen::Vector3d& scene_max, const PixelRect& view,
                                 double azimuth_deg, double elevation_deg)
    : center_world_(0.5 * (scene_min + scene_max)), center_px_(view.center()) {
  const double azimuth = azimuth_deg * std::numbers::pi / 180.0;
  const double elevation = elevation_deg * std::numbers::pi / 180.0;
  // Screen right stays horizontal; screen up tilts from z towards the view direction.
  right_ = Eigen::Vector3d(std::cos(azimuth), std::sin(azimuth), 0.0);
  up_ = Eigen::Vector3d(-std::sin(elevation) * std::sin(azimuth), std::sin(elevation) * std::cos(azimuth), std::cos(elevation));
  toward_viewer_ = right_.cross(up_);
  // The box is centrally symmetric, so its projection is too: half-extents fix the scale.
  const Eigen::Vector3d half_size = 0.5 * (scene_max - scene_min).cwiseAbs();
  const double half_width = right_.cwiseAbs().dot(half_size);
  const double half_height = up_.cwiseAbs().dot(half_size);
  const double scale_x = half_width > 0.0 ? 0.5 * view.width / half_width : std::numeric_limits<double>::infinity();
  const double scale_y = half_height > 0.0 ? 0.5 * view.height / half_height : std::numeric_limits<double>::infinity();
  scale_ = std::min(scale_x, scale_y);
}

Eigen::Vector2d SceneProjection::toPixel(const Eigen::Vector3d& p_world) const {
  const Eigen::Vector3d d = p_world - center_world_;
  return center_px_ + scale_ * Eigen::Vector2d(right_.dot(d), -up_.dot(d));
}

double SceneProjection::depth(const Eigen::Vector3d& p_world) const { return toward_viewer_.dot(p_world - center_world_); }

std::string scenePlotSvg(const std::vector<Polyline3>& polylines, const std::vector<Box3>& boxes, const ScenePlotOptions& options) {
  checkInputs(polylines, boxes, options);
  const double width = options.width_px;
  const double height = options.height_px;

  std::vector<detail::LegendEntry> legend;
  for (std::size_t i = 0; i < polylines.size(); ++i) {
    const Polyline3& polyline = polylines[i];
    if (!polyline.label.empty()) {
      legend.push_back({polyline.label, polyline.color.empty() ? detail::paletteColor(i) : polyline.color, polyline.dashed, polyline.width});
    }
  }
  const double legend_width = detail::legendWidth(legend);
  const double top = (options.title.empty() ? 0.0 : kTitleBandPx) + 0.5 * kMarginPx;
  const double right = width - kMarginPx - (legend_width > 0.0 ? legend_width + kLegendGapPx : 0.0);
  const PixelRect view{kMarginPx, top, std::max(right - kMarginPx, 0.25 * width), std::max(height - top - kMarginPx, 0.25 * height)};

  const auto [lo, hi] = sceneBounds(polylines, boxes);
  const SceneProjection projection(lo, hi, view, options.azimuth_deg, options.elevation_deg);
  // One step for x and y, so that the floor grid has square cells.
  const TickStep floor_step = niceStep(std::max(hi.x() - lo.x(), hi.y() - lo.y()), 6);

  SvgDocument doc(width, height);
  doc.rect({0.0, 0.0, width, height}, Style{.fill = "#ffffff"});
  if (!options.title.empty()) doc.text({kMarginPx, 20.0}, options.title, TextStyle{.size_px = kTitleFontPx, .bold = true});
  drawFloorAndOutline(doc, projection, lo, hi, floor_step);
  drawAxes(doc, projection, lo, hi, floor_step);
  for (const std::size_t i : paintOrder(boxes, projection)) drawBox(doc, boxes[i], projection);
  for (std::size_t i = 0; i < polylines.size(); ++i) drawPolyline(doc, projection, polylines[i], i);
  detail::drawLegend(doc, legend, {width - legend_width - kLegendGapPx, top});
  return doc.str();
}

}  // namespace quadtrack::plot
