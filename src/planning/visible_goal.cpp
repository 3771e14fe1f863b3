#include "planning/visible_goal.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>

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

std::optional<Eigen::Vector3d> visibleGoal(const map::VoxelGrid& grid, const Eigen::Vector3d& goal_world,
                                           const Eigen::Vector3d& target_world, double tan_half_fov,
                                           double search_radius_m) {
  const map::VoxelIndex centre = grid.worldToIndex(goal_world);
  const int reach = static_cast<int>(std::min(std::floor(search_radius_m / grid.resolution()),
                                              static_cast<double>(grid.dims().maxCoeff())));
  const std::int64_t reach2 = static_cast<std::int64_t>(reach) * reach;
  std::optional<Eigen::Vector3d> best;
  std::int64_t best2 = reach2 + 1;
  auto consider = [&](const map::VoxelIndex& offset) {
    const std::int64_t d2 = offset.cast<std::int64_t>().squaredNorm();
    // Strictly closer wins: ties keep the first in shell, z, y, x order (deterministic).
    if (d2 > reach2 || d2 >= best2) return;
    const map::VoxelIndex candidate = centre + offset;
    if (!grid.isFree(candidate)) return;
    const Eigen::Vector3d p_world = grid.voxelCenter(candidate);
    if (!seesTarget(grid, p_world, target_world, tan_half_fov)) return;
    best = p_world;
    best2 = d2;
  };
  consider(map::VoxelIndex::Zero());
  // Shells of growing Chebyshev radius r hold only voxels with d² >= r²: stop at the first
  // that cannot beat the best found.
  for (int r = 1; r <= reach && static_cast<std::int64_t>(r) * r < best2; ++r) {
    for (int dz = -r; dz <= r; ++dz) {
      for (int dy = -r; dy <= r; ++dy) {
        const bool on_face = std::abs(dz) == r || std::abs(dy) == r;
        for (int dx = -r; dx <= r; dx += on_face ? 1 : 2 * r) consider(map::VoxelIndex(dx, dy, dz));
      }
    }
  }
  return best;
}

}  // namespace quadtrack::planning
