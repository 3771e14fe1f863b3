#pragma once
// The floor as the UGV sees it: the room's rectangle and the footprints of the obstacles it
// cannot drive under, with the exact clearance of any floor point (its distance to the
// nearest footprint or wall, less that footprint's extra margin) and a shortest route
// between two points that keeps a given clearance (8-connected A* on a grid of cells, then
// shortened by straight cuts). The extra margin keeps a route farther from tall obstacles,
// which the UAV flying above the UGV must clear too, than from low ones it flies over.

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "common/axis_box.hpp"

namespace quadtrack::worldgen {

/// An axis-aligned rectangle of the floor, m.
struct FloorRect {
  Eigen::Vector2d min = Eigen::Vector2d::Zero();
  Eigen::Vector2d max = Eigen::Vector2d::Zero();
};

/// Distance from p to the rectangle (0 inside it).
double distanceToRect(const FloorRect& rect, const Eigen::Vector2d& p);

/// What blocks the floor: an obstacle's footprint, and how much more clearance it needs.
struct Footprint {
  FloorRect rect;
  double extra_m = 0.0;
};

/// The drivable floor of a room with obstacles.
class FloorMap {
 public:
  /// The floor of `room` (its xy extent) with the footprints of the obstacles whose bottom
  /// lies below `clearance_height` (m above the floor): the UGV cannot pass under them.
  /// Those whose top reaches `tall_height` (m above the floor), and the room's walls, need
  /// `tall_extra` m more clearance. cell_size (m, > 0) is the route search's grid spacing.
  /// Throws std::invalid_argument for an invalid room or cell size.
  FloorMap(const common::AxisBox& room, const std::vector<common::AxisBox>& obstacles, double clearance_height,
           double tall_height, double tall_extra, double cell_size);

  /// The smallest distance from p to a footprint less its extra margin, or to a wall less
  /// tall_extra, m; ≤ 0 on or beyond them.
  double clearance(const Eigen::Vector2d& p) const;

  /// True when every point of the segment a-b (sampled at a tenth of a cell) has at least
  /// `clearance` m of clearance.
  bool segmentClear(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double clearance) const;

  /// The shortest 8-connected route between the cells of `from` and `to` whose cell centres
  /// all keep `clearance` m, shortened by straight cuts that keep it too: the corner points
  /// from `from` to `to`. nullopt when either end lacks the clearance or no route exists.
  std::optional<std::vector<Eigen::Vector2d>> route(const Eigen::Vector2d& from, const Eigen::Vector2d& to,
                                                    double clearance) const;

  /// The room's floor rectangle.
  const FloorRect& room() const { return room_; }
  /// The footprints that block the UGV.
  const std::vector<Footprint>& footprints() const { return footprints_; }

 private:
  Eigen::Vector2i cellOf(const Eigen::Vector2d& p) const;
  Eigen::Vector2d centreOf(const Eigen::Vector2i& cell) const;
  std::vector<Eigen::Vector2d> shortcut(const std::vector<Eigen::Vector2d>& points, double clearance) const;

  FloorRect room_;
  std::vector<Footprint> footprints_;
  double wall_extra_;
  double cell_size_;
  Eigen::Vector2i cells_;  ///< per axis
  std::vector<float> cell_clearance_;  ///< at the cell centres, row-major (x fastest)
};

}  // namespace quadtrack::worldgen
