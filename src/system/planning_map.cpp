#include "system/planning_map.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>

#include <fmt/format.h>

#include "common/angles.hpp"
#include "common/input_error.hpp"
#include "map/pcd_io.hpp"
#include "system/sim_setup.hpp"

namespace quadtrack::system {

map::VoxelGrid buildPlanningMap(const scenario::Scenario& scenario) {
  // The scenario loader validated bounds and resolution; this only guards callers that
  // build a Scenario by hand.
  std::optional<map::VoxelGrid> made;
  try {
    made.emplace(scenario.world.bounds, scenario.world.resolution);
  } catch (const std::invalid_argument& error) {
    throw common::InputError(fmt::format("{}: world: {}", scenario.source, error.what()));
  }
  map::VoxelGrid& grid = *made;
  for (const common::AxisBox& box : scenario.world.obstacles) grid.addBox(box);
  if (scenario.world.pointcloud_path) grid.addPoints(map::readPcdFile(*scenario.world.pointcloud_path).points);
  grid.inflate(scenario.uav.radius);
  return std::move(grid);
}

double tanNarrowHalfFov(const RigCamera& camera) {
  const common::PinholeCamera& K = camera.spec.intrinsics;
  const double horizontal = std::min(K.cx, camera.spec.width - K.cx) / K.fx;
  const double vertical = std::min(K.cy, camera.spec.height - K.cy) / K.fy;
  return std::min(horizontal, vertical);
}

// How far the horizontal ray from p_world along yaw_rad runs through unoccupied voxels of
// the room, in half-voxel steps up to range_m.
static double openDistance(const map::VoxelGrid& grid, const Eigen::Vector3d& p_world, double yaw_rad, double range_m) {
  const Eigen::Vector3d direction(std::cos(yaw_rad), std::sin(yaw_rad), 0.0);
  const double step_m = 0.5 * grid.resolution();
  double open_m = 0.0;
  for (double d = step_m; d <= range_m; d += step_m) {
    const std::optional<map::VoxelIndex> voxel = grid.indexOf(p_world + d * direction);
    if (!voxel || grid.isOccupied(*voxel)) break;
    open_m = d;
  }
  return open_m;
}

double mostOpenYaw(const map::VoxelGrid& grid, const Eigen::Vector3d& p_world, double yaw_now_rad, double range_m) {
  constexpr int kHeadings = 36;
  double best_yaw = yaw_now_rad;
  double best_open_m = -1.0;
  double best_turn = 0.0;
  for (int k = 0; k < kHeadings; ++k) {
    const double yaw = common::wrapAngle(2.0 * M_PI * k / kHeadings);
    const double open_m = openDistance(grid, p_world, yaw, range_m);
    const double turn = std::abs(common::wrapAngle(yaw - yaw_now_rad));
    const bool more_open = open_m > best_open_m + grid.resolution();
    const bool as_open_nearer = std::abs(open_m - best_open_m) <= grid.resolution() && turn < best_turn;
    if (!more_open && !as_open_nearer) continue;
    best_yaw = yaw;
    best_open_m = std::max(open_m, best_open_m);
    best_turn = turn;
  }
  return best_yaw;
}

double tagFootprintRadius(double height_m, double tan_half_fov, double tag_size_m) {
  return std::max(0.0, height_m * tan_half_fov - tag_size_m / std::sqrt(2.0));
}

common::AxisBox flyableRoom(const scenario::Scenario& scenario) {
  const double margin_m = scenario.uav.radius + scenario.world.resolution;
  common::AxisBox room = scenario.world.bounds;
  room.min.array() += margin_m;
  room.max.array() -= margin_m;
  return room;
}

planning::TrackingPlannerOptions trackingPlannerOptions(const scenario::Scenario& scenario) {
  planning::TrackingPlannerOptions options;
  options.offset = scenario.tracking.offset;
  options.qp.weight_tracking = scenario.tracking.weight_tracking;
  options.qp.weight_length = scenario.tracking.weight_length;
  options.qp.max_velocity = scenario.uav.max_velocity;
  options.qp.max_acceleration = scenario.uav.max_acceleration;
  if (scenario.planner.horizon) options.horizon = *scenario.planner.horizon;
  // The band: the whole tag inside the circle the footprint holds at any yaw (its radius
  // the narrow half-width, less the tag's half diagonal), as a square inscribed in it,
  // since the band is per axis. E.g. 0.32 m at 0.8 m above the tag, 0.69 m at 1.5 m.
  const double tan_half_fov = tanNarrowHalfFov(sensorRigFor(scenario).tag_camera);
  const double radius = tagFootprintRadius(options.offset.z(), tan_half_fov, scenario.target.tag.size);
  options.visibility.tan_half_fov = tan_half_fov;
  options.visibility.half_width_m = radius / std::sqrt(2.0);
  return options;
}

HorizonOptions horizonOptions(const scenario::Scenario& scenario) {
  HorizonOptions options;
  if (scenario.planner.min_horizon) options.min_s = *scenario.planner.min_horizon;
  if (scenario.planner.max_heading_change) options.max_heading_change_rad = *scenario.planner.max_heading_change;
  if (scenario.planner.view_fraction) options.view_fraction = *scenario.planner.view_fraction;
  if (scenario.planner.lost_horizon) options.lost_max_s = *scenario.planner.lost_horizon;
  return options;
}

}  // namespace quadtrack::system
