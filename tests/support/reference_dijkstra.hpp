#pragma once
// A plain Dijkstra over the same graph as AStarPlanner (26-connected free voxels, no
// corner cutting), written independently of it: the optimality oracle for A* tests and
// the baseline of the search benchmarks.

#include "map/voxel_grid.hpp"

namespace quadtrack::test {

/// Cost (m, through voxel centres) of the shortest path, or +infinity when unreachable.
double referenceShortestPathCost(const map::VoxelGrid& grid, const map::VoxelIndex& start, const map::VoxelIndex& goal);

/// True when a step between 26-neighbours a and b keeps to free voxels: every voxel of the
/// block the step spans is free.
bool isStepFree(const map::VoxelGrid& grid, const map::VoxelIndex& a, const map::VoxelIndex& b);

}  // namespace quadtrack::test
