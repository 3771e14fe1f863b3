#pragma once
// The 3D figure of a run as SVG: trajectories of the UAV and the target among the box
// obstacles (the paper's Fig. 7 and 9), in an orthographic axonometric view with z up.
// Orthographic keeps lengths comparable across the scene, and the top view (elevation
// 90°) is an exact x-y plan, the easiest way to read a tracking run.

#include <string>
#include <vector>

#include <Eigen/Core>

#include "plot/svg_document.hpp"

namespace quadtrack::plot {

/// A path in world coordinates (m); a point with a non-finite coordinate breaks the line.
/// (All members initialized, as Series.)
struct Polyline3 {
  std::string label = {};  ///< legend text; empty: not in the legend
  std::vector<Eigen::Vector3d> points_world = {};
  std::string color = {};  ///< CSS colour; empty: the palette colour of the polyline's position
  bool dashed = false;
  double width = 1.5;  ///< px, > 0
};

/// An axis-aligned box (an obstacle), drawn with its faces shaded by orientation.
struct Box3 {
  Eigen::Vector3d min = Eigen::Vector3d::Zero();  ///< m, world; min <= max, finite
  Eigen::Vector3d max = Eigen::Vector3d::Zero();
  std::string color = {};  ///< "#rrggbb" or "#rgb" (shading needs the channels); empty: grey
  double opacity = 0.8;    ///< in [0, 1]
};

/// Size and view direction of the figure.
struct ScenePlotOptions {
  std::string title = {};
  int width_px = 800;
  int height_px = 600;
  /// Rotation of the view about z, counter-clockwise seen from above: 0 looks from -y
  /// towards +y with x to the right; -60 looks from the -x, -y side.
  double azimuth_deg = -60.0;
  /// Angle of the view above the x-y plane, in [0, 90]; 90 is the plan (x right, y up).
  double elevation_deg = 30.0;

  /// False, with a message naming the option, when a value is out of range.
  bool isValid(std::string* error) const;
};

/// Orthographic projection of a world box into a pixel rectangle, uniformly scaled so the
/// box's projection fits the rectangle and centred in it.
class SceneProjection {
 public:
  /// Projection of the box [scene_min, scene_max] (min < max on some axis) seen from
  /// azimuth_deg and elevation_deg (as in ScenePlotOptions) into view.
  SceneProjection(const Eigen::Vector3d& scene_min, const Eigen::Vector3d& scene_max, const PixelRect& view,
                  double azimuth_deg, double elevation_deg);

  /// The pixel where p_world appears.
  Eigen::Vector2d toPixel(const Eigen::Vector3d& p_world) const;
  /// Distance of p_world towards the viewer along the view direction (m, relative to the
  /// scene centre): of two points covering the same pixel, the larger depth is in front.
  double depth(const Eigen::Vector3d& p_world) const;
  /// Unit vector from the scene towards the viewer.
  const Eigen::Vector3d& towardViewer() const { return toward_viewer_; }
  /// Pixels per metre.
  double scale() const { return scale_; }

 private:
  Eigen::Vector3d center_world_;
  Eigen::Vector3d right_;          // world direction drawn to the right
  Eigen::Vector3d up_;             // world direction drawn upwards
  Eigen::Vector3d toward_viewer_;  // right × up
  Eigen::Vector2d center_px_;
  double scale_ = 1.0;
};

/// The scene: a floor grid and the outline of the scene's bounding box (z = 0 is always
/// in it, the ground the target drives on), tick labels in metres, the boxes' visible
/// faces painted far to near, the polylines on top and a legend. Throws
/// std::invalid_argument for invalid options, boxes or polyline widths.
std::string scenePlotSvg(const std::vector<Polyline3>& polylines, const std::vector<Box3>& boxes,
                         const ScenePlotOptions& options);

}  // namespace quadtrack::plot
