#include "worldgen/floor_map.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <stdexcept>

namespace quadtrack::worldgen {

double distanceToRect(const FloorRect& rect, const Eigen::Vector2d& p) {
  const Eigen::Vector2d outside = (rect.min - p).cwiseMax(p - rect.max).cwiseMax(0.0);
  return outside.norm();
}

FloorMap::FloorMap(const common::AxisBox& room, const std::vector<common::AxisBox>& obstacles,
                   double clearance_height, double tall_height, double tall_extra, double cell_size)
    : room_{room.min.head<2>(), room.max.head<2>()}, wall_extra_(tall_extra), cell_size_(cell_size) {
  if (!room.isValid() || !(cell_size > 0.0) || !std::isfinite(cell_size)) {
    throw std::invalid_argument("FloorMap: invalid room or cell size");
  }
  const double floor_z = room.min.z();
  for (const common::AxisBox& box : obstacles) {
    if (box.min.z() - floor_z >= clearance_height) continue;
    const double extra = box.max.z() - floor_z >= tall_height ? tall_extra : 0.0;
    footprints_.push_back({{box.min.head<2>(), box.max.head<2>()}, extra});
  }
  const Eigen::Vector2d size = room_.max - room_.min;
  cells_ = (size / cell_size_).array().floor().cast<int>().max(1).matrix();
  cell_clearance_.resize(static_cast<std::size_t>(cells_.x()) * cells_.y());
  for (int y = 0; y < cells_.y(); ++y) {
    for (int x = 0; x < cells_.x(); ++x) {
      cell_clearance_[static_cast<std::size_t>(y) * cells_.x() + x] =
          static_cast<float>(clearance(centreOf({x, y})));
    }
  }
}

double FloorMap::clearance(const Eigen::Vector2d& p) const {
  // The walls: the distance to the room's boundary from inside, 0 outside.
  const Eigen::Vector2d to_min = p - room_.min;
  const Eigen::Vector2d to_max = room_.max - p;
  double nearest = std::max(0.0, std::min(to_min.minCoeff(), to_max.minCoeff())) - wall_extra_;
  for (const Footprint& footprint : footprints_) {
    nearest = std::min(nearest, distanceToRect(footprint.rect, p) - footprint.extra_m);
  }
  return nearest;
}

bool FloorMap::segmentClear(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double clearance_m) const {
  const double step = 0.1 * cell_size_;
  const int samples = 1 + static_cast<int>(std::ceil((b - a).norm() / step));
  for (int k = 0; k <= samples; ++k) {
    const double s = static_cast<double>(k) / samples;
    if (clearance((1.0 - s) * a + s * b) < clearance_m) return false;
  }
  return true;
}

Eigen::Vector2i FloorMap::cellOf(const Eigen::Vector2d& p) const {
  const Eigen::Vector2i cell = ((p - room_.min) / cell_size_).array().floor().cast<int>();
  return cell.cwiseMax(0).cwiseMin(cells_ - Eigen::Vector2i::Ones());
}

Eigen::Vector2d FloorMap::centreOf(const Eigen::Vector2i& cell) const {
  return room_.min + cell_size_ * (cell.cast<double>().array() + 0.5).matrix();
}

std::optional<std::vector<Eigen::Vector2d>> FloorMap::route(const Eigen::Vector2d& from, const Eigen::Vector2d& to,
                                                            double clearance_m) const {
  if (clearance(from) < clearance_m || clearance(to) < clearance_m) return std::nullopt;
  const auto index = [&](const Eigen::Vector2i& c) { return static_cast<std::size_t>(c.y()) * cells_.x() + c.x(); };
  const auto free = [&](const Eigen::Vector2i& c) {
    return (c.array() >= 0).all() && (c.array() < cells_.array()).all() && cell_clearance_[index(c)] >= clearance_m;
  };
  const Eigen::Vector2i start = cellOf(from);
  const Eigen::Vector2i goal = cellOf(to);
  const auto heuristic = [&](const Eigen::Vector2i& c) {  // octile distance: exact without obstacles
    const Eigen::Vector2i d = (goal - c).cwiseAbs();
    return std::max(d.x(), d.y()) + (std::sqrt(2.0) - 1.0) * std::min(d.x(), d.y());
  };
  std::vector<double> cost(cell_clearance_.size(), std::numeric_limits<double>::infinity());
  std::vector<std::size_t> parent(cell_clearance_.size(), 0);
  using Entry = std::pair<double, std::size_t>;  // (f, cell), smallest f first
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  cost[index(start)] = 0.0;
  open.push({heuristic(start), index(start)});
  while (!open.empty()) {
    const auto [f, at] = open.top();
    open.pop();
    const Eigen::Vector2i cell(static_cast<int>(at % cells_.x()), static_cast<int>(at / cells_.x()));
    if (f > cost[at] + heuristic(cell) + 1e-9) continue;  // a stale entry
    if (cell == goal) break;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const Eigen::Vector2i next = cell + Eigen::Vector2i(dx, dy);
        if ((dx == 0 && dy == 0) || !free(next)) continue;
        // A diagonal step needs both cells beside it free, so that it cuts no corner.
        if (dx != 0 && dy != 0 && !(free(cell + Eigen::Vector2i(dx, 0)) && free(cell + Eigen::Vector2i(0, dy)))) continue;
        const double g = cost[at] + ((dx != 0 && dy != 0) ? std::sqrt(2.0) : 1.0);
        if (g >= cost[index(next)]) continue;
        cost[index(next)] = g;
        parent[index(next)] = at;
        open.push({g + heuristic(next), index(next)});
      }
    }
  }
  if (!std::isfinite(cost[index(goal)])) return std::nullopt;
  std::vector<Eigen::Vector2d> points{to};
  for (std::size_t at = parent[index(goal)]; at != index(start) && index(goal) != index(start); at = parent[at]) {
    points.push_back(centreOf({static_cast<int>(at % cells_.x()), static_cast<int>(at / cells_.x())}));
  }
  points.push_back(from);
  std::reverse(points.begin(), points.end());
  return shortcut(points, clearance_m);
}

std::vector<Eigen::Vector2d> FloorMap::shortcut(const std::vector<Eigen::Vector2d>& points, double clearance_m) const {
  // Greedy: from each kept point, straight on along the route while the cut stays clear.
  std::vector<Eigen::Vector2d> kept{points.front()};
  std::size_t at = 0;
  while (at + 1 < points.size()) {
    std::size_t next = at + 1;
    while (next + 1 < points.size() && segmentClear(points[at], points[next + 1], clearance_m)) ++next;
    kept.push_back(points[next]);
    at = next;
  }
  return kept;
}

}  // namespace quadtrack::worldgen
