#include "planning/visible_goal.hpp"

#include <algorithm>
#include <cmath>

namespace quadtrack::planning {

bool lineOfSight(const map::VoxelGrid& grid, const Eigen::Vector3d& a_world, const Eigen::Vector3d& b_world) {
  const double length = (b_world - a_world).norm();
  const int steps = std::max(1, static_cast<int>(std::ceil(length / (0.25 * grid.resolution()))));
  for (int k = 0; k <= steps; ++k) {
    const Eigen::Vector3d p = a_world + (b_world - a_world) * (static_cast<double>(k) / steps);
    if (grid.isOccupied(grid.worldToIndex(p))) return false;
  }
  return true;
}

bool seesTarget(const map::VoxelGrid& grid, const Eigen::Vector3d& camera_world, const Eigen::Vector3d& target_world,
                double tan_half_fov) {
  const double height = camera_world.z() - target_world.z();
  if (!(height > 0.0)) return false;
  if ((camera_world - target_world).head<2>().norm() > tan_half_fov * height) return false;
  return lineOfSight(grid, camera_world, target_world);
}

bool clearViewpoint(const map::VoxelGrid& grid, const Eigen::Vector3d& viewpoint_world, const Eigen::Vector3d& target_world) {
  const std::optional<map::VoxelIndex> voxel = grid.indexOf(viewpoint_world);
  return voxel && grid.isFree(*voxel) && lineOfSight(grid, viewpoint_world, target_world);
}

std::optional<Eigen::Vector3d> visibleGoal(const map::VoxelGrid& grid, const Eigen::Vector3d& goal_world,
                                           const Eigen::Vector3d& target_world, double tan_half_fov,
                                           double search_radius_m) {
  const std::optional<map::VoxelIndex> found =
      grid.nearestFreeWhere(grid.worldToIndex(goal_world), search_radius_m, [&](const map::VoxelIndex& candidate) {
        return seesTarget(grid, grid.voxelCenter(candidate), target_world, tan_half_fov);
      });
  if (!found) return std::nullopt;
  return grid.voxelCenter(*found);
}

}  // namespace quadtrack::planning
