#include "worldgen/world_generator.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include <fmt/format.h>

#include "common/random_draws.hpp"
#include "common/validation.hpp"
#include "sim/ugv.hpp"
#include "worldgen/floor_map.hpp"

namespace quadtrack::worldgen {

using common::AxisBox;
using common::reportInvalid;

namespace {

constexpr double kTagHeight = 0.2;        // m, the tag centre above the floor (the UGV's top)
constexpr double kUgvClearanceHeight = 0.3;  // m: the UGV (0.2 m tall) drives under what starts higher
constexpr double kUavRadius = 0.2;        // m, as the paper's scenarios
constexpr double kMaxTurnRate = 1.5;      // rad/s, a small UGV's turn in place
// The UGV's body is 0.45 × 0.35 m: its half-diagonal is 0.285 m. Its centre keeps 0.30 m
// (kDriven) from everything while it drives the corners; the planned corner points keep
// 0.35 m, and the UAV above the UGV 0.1 m more from what reaches its altitude band.
constexpr double kDrivenClearance = 0.30;
constexpr double kRouteClearance = 0.35;
constexpr double kTallExtra = 0.10;
constexpr double kCellSize = 0.1;          // m, the route grid (the planning map's resolution)
constexpr double kMaxRouteLength = 30.0;   // m
constexpr double kMinLegLength = 2.0;      // m between consecutive chosen waypoints

/// Uniform draws from mt19937_64's bits: the same numbers from every standard library.
class Draws {
 public:
  explicit Draws(std::uint64_t seed) : rng_(seed) {}
  double uniform(double lo, double hi) { return lo + (hi - lo) * static_cast<double>(rng_() >> 11) * 0x1.0p-53; }
  /// An integer in [lo, hi].
  int integer(int lo, int hi) { return std::min(hi, lo + static_cast<int>(uniform(0.0, hi - lo + 1.0))); }
  bool chance(double p) { return uniform(0.0, 1.0) < p; }

 private:
  std::mt19937_64 rng_;
};

/// The room and its obstacles, before a route is planned through them.
struct Layout {
  AxisBox room;
  std::vector<AxisBox> obstacles;
  /// Where the route's chosen waypoints may be drawn: in order, one region per waypoint
  /// (walls: one per bay), or a single region for all of them.
  std::vector<AxisBox> waypoint_regions;
  bool ordered_regions = false;
};

AxisBox box(double x0, double y0, double z0, double x1, double y1, double z1) {
  return AxisBox{Eigen::Vector3d(x0, y0, z0), Eigen::Vector3d(x1, y1, z1)};
}

double round2(double value) { return std::round(value * 100.0) / 100.0; }

AxisBox rounded(const AxisBox& b) {
  return box(round2(b.min.x()), round2(b.min.y()), round2(b.min.z()), round2(b.max.x()), round2(b.max.y()),
             round2(b.max.z()));
}

AxisBox roomOf(Draws& draws, double x_lo, double x_hi, double y_lo, double y_hi, double z_lo, double z_hi,
               double min_height) {
  const double height = std::max(round2(draws.uniform(z_lo, z_hi)), min_height);
  return box(0.0, 0.0, 0.0, round2(draws.uniform(x_lo, x_hi)), round2(draws.uniform(y_lo, y_hi)), height);
}

/// Horizontal gap between two boxes' footprints (0 when they overlap).
double footprintGap(const AxisBox& a, const AxisBox& b) {
  const Eigen::Vector2d gap = (a.min.head<2>() - b.max.head<2>()).cwiseMax(b.min.head<2>() - a.max.head<2>());
  return gap.cwiseMax(0.0).norm();
}

/// Adds `candidate` unless its footprint comes within min_gap of one already placed.
bool placeApart(std::vector<AxisBox>* placed, const AxisBox& candidate, double min_gap) {
  for (const AxisBox& other : *placed) {
    if (footprintGap(other, candidate) < min_gap) return false;
  }
  placed->push_back(candidate);
  return true;
}

AxisBox inset(const AxisBox& room, double margin) {
  AxisBox inner = room;
  inner.min.head<2>().array() += margin;
  inner.max.head<2>().array() -= margin;
  return inner;
}

// Pillars of 0.2-0.6 m, floor to ceiling, 1.4 m apart at least (so that the UGV and the
// UAV above it pass between any two), about one per 11 m² of floor.
Layout forest(Draws& draws, double min_room_height) {
  Layout layout;
  layout.room = roomOf(draws, 9.0, 14.0, 7.0, 10.0, 2.8, 3.5, min_room_height);
  const Eigen::Vector3d size = layout.room.size();
  const int wanted = static_cast<int>(std::round(size.x() * size.y() * draws.uniform(0.06, 0.12)));
  for (int tries = 0; tries < 50 * wanted && static_cast<int>(layout.obstacles.size()) < wanted; ++tries) {
    const double side_x = draws.uniform(0.2, 0.6);
    const double side_y = draws.chance(0.5) ? side_x : draws.uniform(0.2, 0.6);
    const double x = draws.uniform(0.8, size.x() - 0.8 - side_x);
    const double y = draws.uniform(0.8, size.y() - 0.8 - side_y);
    placeApart(&layout.obstacles, rounded(box(x, y, 0.0, x + side_x, y + side_y, size.z())), 1.4);
  }
  layout.waypoint_regions = {inset(layout.room, 0.6)};
  return layout;
}

// 1-3 floor-to-ceiling walls across the room (along y), each with a doorway the UAV can fly
// through and, in 60 % of them, a hole only the UGV fits through (floor to 0.35-0.45 m, as
// paper_obstacles' 0.35 m). The route goes from the first bay to the last, one waypoint per bay:
// the room is about as long as the route wanted, with a wall per 3.5 m of it at most.
Layout walls(Draws& draws, double min_room_height, double wanted_length) {
  Layout layout;
  const double length = std::clamp(wanted_length, 6.0, 14.0);
  layout.room = roomOf(draws, 0.8 * length, length, 6.0, 9.0, 2.6, 3.2, min_room_height);
  const Eigen::Vector3d size = layout.room.size();
  const int count = draws.integer(1, std::clamp(static_cast<int>(size.x() / 3.5), 1, 3));
  std::vector<double> wall_x;
  double bay_start = 0.0;
  for (int k = 0; k < count; ++k) {
    const double x = size.x() * (k + 1) / (count + 1) + draws.uniform(-0.5, 0.5);
    const double thickness = draws.uniform(0.15, 0.3);
    const double door_width = draws.uniform(1.1, 1.8);
    const double door_y = draws.uniform(0.3, size.y() - 0.3 - door_width);
    std::vector<std::pair<double, double>> gaps{{door_y, door_y + door_width}};
    if (draws.chance(0.6)) {
      const double hole_width = draws.uniform(1.0, 1.3);
      const double hole_y = draws.uniform(0.3, size.y() - 0.3 - hole_width);
      const bool apart = hole_y + hole_width + 0.5 < door_y || hole_y > door_y + door_width + 0.5;
      if (apart) {
        // Below 0.5 m: a 0.4 m sphere fits under 0.5 m exactly, and the planning map's
        // 0.1 m voxels then leave it a layer; under 0.45 m no voxel is free.
        const double hole_top = draws.uniform(0.35, 0.45);
        gaps.emplace_back(hole_y, hole_y + hole_width);
        layout.obstacles.push_back(rounded(box(x, hole_y, hole_top, x + thickness, hole_y + hole_width, size.z())));
      }
    }
    std::sort(gaps.begin(), gaps.end());
    double y = 0.0;
    for (const auto& [gap_lo, gap_hi] : gaps) {
      if (gap_lo > y) layout.obstacles.push_back(rounded(box(x, y, 0.0, x + thickness, gap_lo, size.z())));
      y = gap_hi;
    }
    if (y < size.y()) layout.obstacles.push_back(rounded(box(x, y, 0.0, x + thickness, size.y(), size.z())));
    // The start near the room's first end, a waypoint in every bay between two walls.
    const double region_x_lo = k == 0 ? 0.6 : bay_start + 0.6;
    const double region_x_hi = k == 0 ? std::min(1.6, x - 0.6) : x - 0.6;
    layout.waypoint_regions.push_back(box(region_x_lo, 0.6, 0.0, region_x_hi, size.y() - 0.6, size.z()));
    bay_start = x + thickness;
  }
  // The end near the other.
  const double end_x_lo = std::max(bay_start + 0.6, size.x() - 1.6);
  layout.waypoint_regions.push_back(box(end_x_lo, 0.6, 0.0, size.x() - 0.6, size.y() - 0.6, size.z()));
  layout.ordered_regions = true;
  return layout;
}

// Rows of shelves along x, 0.4-0.7 m deep and 1.0-2.4 m high (some below the UAV, some
// above it), aisles of 1.5-2.4 m between them and cross aisles of 1.2-1.8 m through them.
Layout aisles(Draws& draws, double min_room_height) {
  Layout layout;
  layout.room = roomOf(draws, 10.0, 15.0, 8.0, 12.0, 3.0, 4.0, min_room_height);
  const Eigen::Vector3d size = layout.room.size();
  const double aisle = draws.uniform(1.5, 2.4);
  const double depth = draws.uniform(0.4, 0.7);
  for (double y = draws.uniform(1.2, 2.0); y + depth + 1.2 < size.y(); y += depth + aisle) {
    const double height = draws.uniform(1.0, 2.4);
    const int units = draws.integer(2, 3);
    const double x_lo = 1.5;
    const double x_hi = size.x() - 1.5;
    const double cross = draws.uniform(1.2, 1.8);
    const double unit_length = (x_hi - x_lo - (units - 1) * cross) / units;
    for (int u = 0; u < units; ++u) {
      const double x = x_lo + u * (unit_length + cross);
      layout.obstacles.push_back(rounded(box(x, y, 0.0, x + unit_length, y + depth, height)));
    }
  }
  layout.waypoint_regions = {inset(layout.room, 0.6)};
  return layout;
}

// A furnished room: tables (0.72-0.78 m), sofas (0.8-0.95 m) and, against the walls,
// cabinets (1.8-2.2 m), 1.0 m apart at least.
Layout furnishedRoom(Draws& draws, double min_room_height) {
  Layout layout;
  layout.room = roomOf(draws, 7.0, 11.0, 6.0, 9.0, 2.6, 3.0, min_room_height);
  const Eigen::Vector3d size = layout.room.size();
  const int wanted = draws.integer(5, 9);
  for (int tries = 0; tries < 50 * wanted && static_cast<int>(layout.obstacles.size()) < wanted; ++tries) {
    const int type = draws.integer(0, 2);
    if (type == 2) {  // a cabinet against one of the four walls
      const double width = draws.uniform(0.8, 2.0);
      const double depth = draws.uniform(0.4, 0.6);
      const double height = draws.uniform(1.8, 2.2);
      const int wall = draws.integer(0, 3);
      const bool along_x = wall < 2;
      const double along = draws.uniform(0.0, (along_x ? size.x() : size.y()) - width);
      AxisBox cabinet = along_x ? box(along, 0.0, 0.0, along + width, depth, height)
                                : box(0.0, along, 0.0, depth, along + width, height);
      if (wall == 1) cabinet = box(along, size.y() - depth, 0.0, along + width, size.y(), height);
      if (wall == 3) cabinet = box(size.x() - depth, along, 0.0, size.x(), along + width, height);
      placeApart(&layout.obstacles, rounded(cabinet), 1.0);
      continue;
    }
    const bool table = type == 0;
    double length = table ? draws.uniform(0.8, 1.8) : draws.uniform(1.6, 2.2);
    double width = table ? draws.uniform(0.6, 1.0) : draws.uniform(0.8, 1.0);
    if (draws.chance(0.5)) std::swap(length, width);
    const double height = table ? draws.uniform(0.72, 0.78) : draws.uniform(0.8, 0.95);
    const double x = draws.uniform(1.0, size.x() - 1.0 - length);
    const double y = draws.uniform(1.0, size.y() - 1.0 - width);
    placeApart(&layout.obstacles, rounded(box(x, y, 0.0, x + length, y + width, height)), 1.0);
  }
  layout.waypoint_regions = {inset(layout.room, 0.6)};
  return layout;
}

Layout layoutOf(WorldKind kind, Draws& draws, double min_room_height, double wanted_length) {
  switch (kind) {
    case WorldKind::kForest: return forest(draws, min_room_height);
    case WorldKind::kWalls: return walls(draws, min_room_height, wanted_length);
    case WorldKind::kAisles: return aisles(draws, min_room_height);
    case WorldKind::kRoom: return furnishedRoom(draws, min_room_height);
  }
  return forest(draws, min_room_height);
}

/// A floor point of `region` with clearance ≥ `clearance`, at least min_distance from
/// `previous` when given; nullopt after 200 tries.
std::optional<Eigen::Vector2d> drawWaypoint(Draws& draws, const FloorMap& floor, const AxisBox& region,
                                            double clearance, const std::optional<Eigen::Vector2d>& previous) {
  for (int tries = 0; tries < 200; ++tries) {
    const Eigen::Vector2d p(round2(draws.uniform(region.min.x(), region.max.x())),
                            round2(draws.uniform(region.min.y(), region.max.y())));
    if (floor.clearance(p) < clearance) continue;
    if (previous && (p - *previous).norm() < kMinLegLength) continue;
    return p;
  }
  return std::nullopt;
}

double polylineLength(const std::vector<Eigen::Vector2d>& points) {
  double length = 0.0;
  for (std::size_t i = 1; i < points.size(); ++i) length += (points[i] - points[i - 1]).norm();
  return length;
}

/// The waypoints of a route through the layout about `wanted_length` m long (every corner
/// of the planned legs), or nullopt when a waypoint or a leg cannot be found.
std::optional<std::vector<Eigen::Vector2d>> planRoute(Draws& draws, const Layout& layout, const FloorMap& floor,
                                                      double wanted_length) {
  const auto regionFor = [&](std::size_t leg) {
    return layout.waypoint_regions[std::min(leg, layout.waypoint_regions.size() - 1)];
  };
  const std::optional<Eigen::Vector2d> start = drawWaypoint(draws, floor, regionFor(0), kRouteClearance + 0.2, {});
  if (!start) return std::nullopt;
  std::vector<Eigen::Vector2d> route{*start};
  for (std::size_t leg = 1; leg < 64; ++leg) {
    const bool regions_done = layout.ordered_regions && leg >= layout.waypoint_regions.size();
    if (regions_done || (!layout.ordered_regions && polylineLength(route) >= wanted_length)) break;
    const std::optional<Eigen::Vector2d> next =
        drawWaypoint(draws, floor, regionFor(leg), kRouteClearance + 0.2, route.back());
    if (!next) return std::nullopt;
    const std::optional<std::vector<Eigen::Vector2d>> corners = floor.route(route.back(), *next, kRouteClearance);
    if (!corners) return std::nullopt;
    for (std::size_t i = 1; i < corners->size(); ++i) {
      route.push_back(Eigen::Vector2d(round2((*corners)[i].x()), round2((*corners)[i].y())));
    }
  }
  if (route.size() < 2) return std::nullopt;
  return route;
}

/// True when the UGV driving `path` keeps kDrivenClearance everywhere (its corners are
/// arcs that cut inside the planned ones).
bool drivable(const sim::UgvPath& path, const FloorMap& floor, double speed) {
  const double dt = std::min(0.05, 0.02 / std::max(speed, 1e-3));
  for (double t = 0.0; t <= path.duration_s() + dt; t += dt) {
    if (floor.clearance(path.sample(t).p_world_xy) < kDrivenClearance) return false;
  }
  return true;
}

scenario::Scenario scenarioOf(const GeneratorOptions& options, const Layout& layout,
                              const std::vector<Eigen::Vector2d>& route, double speed, double turn_rate,
                              double height, double duration) {
  scenario::Scenario s;
  s.name = fmt::format("{}_{:03d}", toString(options.kind), options.seed);
  s.duration = std::ceil(duration);
  s.seed = options.seed;
  s.world.bounds = layout.room;
  s.world.resolution = kCellSize;
  s.world.obstacles = layout.obstacles;
  const Eigen::Vector2d first_leg = route[1] - route[0];
  s.uav.start_position = Eigen::Vector3d(route[0].x(), route[0].y(), kTagHeight + height);
  s.uav.start_yaw = round2(std::atan2(first_leg.y(), first_leg.x()));
  s.uav.radius = kUavRadius;
  // Headroom to catch up with a fast target, as obstacle_course_2ms has.
  s.uav.max_velocity = std::max(2.0, round2(speed + 1.0));
  s.uav.max_acceleration = speed > 1.0 ? 4.0 : 3.0;
  s.target.height = kTagHeight;
  s.target.speed = speed;
  s.target.waypoints = route;
  s.target.max_turn_rate = turn_rate;
  s.target.max_acceleration = options.max_acceleration;
  s.tracking.offset = Eigen::Vector3d(0.0, 0.0, height);
  s.source = "generated:" + s.name;
  return s;
}

}  // namespace

const char* toString(WorldKind kind) {
  switch (kind) {
    case WorldKind::kForest: return "forest";
    case WorldKind::kWalls: return "walls";
    case WorldKind::kAisles: return "aisles";
    case WorldKind::kRoom: return "room";
  }
  return "unknown";
}

std::optional<WorldKind> worldKindFromString(const std::string& name) {
  for (WorldKind kind : allWorldKinds()) {
    if (name == toString(kind)) return kind;
  }
  return std::nullopt;
}

std::vector<WorldKind> allWorldKinds() {
  return {WorldKind::kForest, WorldKind::kWalls, WorldKind::kAisles, WorldKind::kRoom};
}

bool GeneratorOptions::isValid(std::string* error) const {
  if (!(std::isfinite(min_speed) && std::isfinite(max_speed) && 0.0 < min_speed && min_speed <= max_speed)) {
    return reportInvalid(error, "speed range must satisfy 0 < min <= max");
  }
  if (max_speed > 2.5) return reportInvalid(error, "speed must be <= 2.5 m/s");
  if (!(std::isfinite(min_height) && std::isfinite(max_height) && 0.5 <= min_height && min_height <= max_height &&
        max_height <= 2.5)) {
    return reportInvalid(error, "height range must satisfy 0.5 <= min <= max <= 2.5 m");
  }
  if (!common::isPositiveFinite(max_lateral_acceleration)) return reportInvalid(error, "max_lateral_acceleration must be > 0");
  if (!common::isPositiveFinite(max_acceleration)) return reportInvalid(error, "max_acceleration must be > 0");
  if (!(std::isfinite(max_duration) && max_duration >= 10.0)) return reportInvalid(error, "max_duration must be >= 10 s");
  if (max_attempts < 1) return reportInvalid(error, "max_attempts must be >= 1");
  return true;
}

std::optional<GeneratedWorld> generateWorld(const GeneratorOptions& options, std::string* error) {
  std::string why;
  if (!options.isValid(&why)) {
    reportInvalid(error, "generator: " + why);
    return std::nullopt;
  }
  // One stream per (kind, seed): worlds of different kinds with one seed are unrelated.
  Draws draws(common::mixBits(options.seed * 4 + static_cast<std::uint64_t>(options.kind)));
  const double speed = round2(draws.uniform(options.min_speed, options.max_speed));
  const double height = round2(draws.uniform(options.min_height, options.max_height));
  const double turn_rate = round2(std::min(kMaxTurnRate, options.max_lateral_acceleration / speed));
  // The UAV flies at tag height + height ± its radius; the room leaves 0.3 m above it.
  const double uav_z = kTagHeight + height;
  const double min_room_height = round2(uav_z + kUavRadius + 0.3);
  const double wanted_length = std::min(kMaxRouteLength, speed * options.max_duration * 2.0 / 3.0);
  sim::UgvOptions ugv;
  ugv.speed_m_s = speed;
  ugv.max_turn_rate_rad_s = turn_rate;
  ugv.max_acceleration_m_s2 = options.max_acceleration;
  for (int attempt = 1; attempt <= options.max_attempts; ++attempt) {
    const Layout layout = layoutOf(options.kind, draws, min_room_height, wanted_length);
    // Tall: what reaches the UAV's band (its centre's lowest height less radius and margin).
    const FloorMap floor(layout.room, layout.obstacles, kUgvClearanceHeight, uav_z - kUavRadius - 0.1, kTallExtra,
                         kCellSize);
    const std::optional<std::vector<Eigen::Vector2d>> route = planRoute(draws, layout, floor, wanted_length);
    if (!route) continue;
    const std::optional<sim::UgvPath> path = sim::UgvPath::create(*route, ugv, &why);
    if (!path || !drivable(*path, floor, speed)) continue;
    const double duration = path->duration_s() + 3.0;
    if (duration > options.max_duration) continue;
    GeneratedWorld world;
    world.scenario = scenarioOf(options, layout, *route, speed, turn_rate, height, duration);
    world.route_length_m = polylineLength(*route);
    world.attempts = attempt;
    const Eigen::Vector3d size = layout.room.size();
    world.description = fmt::format(
        "{} world, seed {}: room {:.2f} x {:.2f} x {:.2f} m, {} obstacles; UGV at {:.2f} m/s (turns <= {:.2f} rad/s) "
        "over {:.1f} m in {:.1f} s; UAV {:.2f} m above the tag",
        toString(options.kind), options.seed, size.x(), size.y(), size.z(), layout.obstacles.size(), speed,
        turn_rate, world.route_length_m, path->duration_s(), height);
    return world;
  }
  reportInvalid(error, fmt::format("no {} world with a drivable route in {} attempts (seed {})", toString(options.kind),
                                   options.max_attempts, options.seed));
  return std::nullopt;
}

}  // namespace quadtrack::worldgen
