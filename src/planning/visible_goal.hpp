#pragma once
// Where the UAV can see the target from when the point above it is taken (issue 17): the
// predicted goal (target plus offset) may fall in a shelf or a wall, or have an obstacle
// between it and the tag. A* alone would move such a goal to the nearest free voxel, which
// can lie behind the obstacle; this moves it to the nearest free voxel with a clear line of
// sight to the target that keeps the target inside the camera's field of view.

#include <optional>

#include <Eigen/Core>

#include "map/voxel_grid.hpp"

namespace quadtrack::planning {

/// Whether the segment from a to b crosses no occupied voxel (obstacles, not their
/// inflation), sampled every quarter voxel; a point outside the grid counts as occupied.
bool lineOfSight(const map::VoxelGrid& grid, const Eigen::Vector3d& a_world, const Eigen::Vector3d& b_world);

/// Whether a camera at `camera_world`, looking straight down, sees `target_world`: the
/// target lies below it, within tan_half_fov of the vertical, in a clear line of sight.
bool seesTarget(const map::VoxelGrid& grid, const Eigen::Vector3d& camera_world, const Eigen::Vector3d& target_world,
                double tan_half_fov);

/// Whether `viewpoint_world` lies in a free voxel with a clear line of sight to the target
/// (the field of view aside): where the UAV can be and see it.
bool clearViewpoint(const map::VoxelGrid& grid, const Eigen::Vector3d& viewpoint_world, const Eigen::Vector3d& target_world);

/// The centre of the free voxel nearest to goal_world, within search_radius_m, that sees
/// target_world (seesTarget), by VoxelGrid::nearestFreeWhere; nullopt when there is none.
std::optional<Eigen::Vector3d> visibleGoal(const map::VoxelGrid& grid, const Eigen::Vector3d& goal_world,
                                           const Eigen::Vector3d& target_world, double tan_half_fov,
                                           double search_radius_m);

}  // namespace quadtrack::planning
