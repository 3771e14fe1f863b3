#pragma once
// The pre-built planning map of a scenario: its boxes and optional point cloud, inflated
// by the UAV radius.

#include "map/voxel_grid.hpp"
#include "scenario/scenario.hpp"

namespace quadtrack::apps {

/// Builds the inflated VoxelGrid of a scenario. Throws common::InputError when the
/// scenario's point cloud cannot be read.
map::VoxelGrid buildPlanningMap(const scenario::Scenario& scenario);

}  // namespace quadtrack::apps
