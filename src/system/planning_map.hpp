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

/// Planner defaults with the scenario's tracking offset, weights λ1 λ2 and UAV limits, and
/// the visibility band sized for the scenario's tag camera, tracking height and tag.
planning::TrackingPlannerOptions trackingPlannerOptions(const scenario::Scenario& scenario);

/// The horizon's adaptation with the scenario's planner.min_horizon, max_heading_change and
/// view_fraction.
HorizonOptions horizonOptions(const scenario::Scenario& scenario);

}  // namespace quadtrack::system
