#pragma once
// What the planner needs from a scenario: the pre-built planning map (its boxes and
// optional point cloud, inflated by the UAV radius) and the planner's options.

#include "map/voxel_grid.hpp"
#include "planning/tracking_planner.hpp"
#include "scenario/scenario.hpp"
#include "system/sim_setup.hpp"
#include "system/tracking_horizon.hpp"

namespace quadtrack::system {

/// Builds the inflated VoxelGrid of a scenario. Throws common::InputError when the
/// scenario's point cloud cannot be read.
map::VoxelGrid buildPlanningMap(const scenario::Scenario& scenario);

/// Tangent of a camera's smaller half field of view (to the nearer image edge).
double tanNarrowHalfFov(const RigCamera& camera);

/// Radius of the disc on the tag's plane, centred under a downward camera height_m above
/// it, in which the whole tag is in view at any yaw: height_m·tan_half_fov less the tag's
/// half diagonal; 0 when nothing is left. The visibility band and the search sweep use it.
double tagFootprintRadius(double height_m, double tan_half_fov, double tag_size_m);

/// Where the UAV's centre may fly: the world's bounds less the UAV's radius and a voxel.
common::AxisBox flyableRoom(const scenario::Scenario& scenario);

/// The heading (rad, of 36) whose horizontal ray from p_world runs farthest through the
/// map's unoccupied voxels within the room, up to range_m; of the equally open ones (within
/// a voxel), the nearest to yaw_now_rad. Where a forward camera sees the most of the room.
double mostOpenYaw(const map::VoxelGrid& grid, const Eigen::Vector3d& p_world, double yaw_now_rad, double range_m);

/// Planner defaults with the scenario's tracking offset, weights λ1 λ2 and UAV limits, and
/// the visibility band sized for the scenario's tag camera, tracking height and tag.
planning::TrackingPlannerOptions trackingPlannerOptions(const scenario::Scenario& scenario);

/// The horizon's adaptation with the scenario's planner.min_horizon, max_heading_change,
/// view_fraction and lost_horizon.
HorizonOptions horizonOptions(const scenario::Scenario& scenario);

}  // namespace quadtrack::system
