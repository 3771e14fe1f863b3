#pragma once
// Seeded random box worlds for property tests and benchmarks.

#include <cstdint>
#include <random>
#include <vector>

#include "common/axis_box.hpp"
#include "map/voxel_grid.hpp"

namespace quadtrack::test {

/// How to draw a random world of box obstacles.
struct RandomWorldSpec {
  common::AxisBox bounds{Eigen::Vector3d(0.0, 0.0, 0.0), Eigen::Vector3d(4.0, 4.0, 2.0)};
  double resolution = 0.2;
  int box_count = 8;
  double min_box_edge = 0.2;   ///< m, horizontal edges
  double max_box_edge = 1.2;   ///< m, horizontal edges
  bool full_height = false;    ///< boxes from floor to ceiling (pillars), else random heights
  double radius = 0.2;         ///< inflation radius, m
};

/// Random boxes inside spec.bounds, drawn from rng.
std::vector<common::AxisBox> randomBoxes(std::mt19937& rng, const RandomWorldSpec& spec);

/// The inflated grid of randomBoxes(rng, spec).
map::VoxelGrid randomWorldGrid(std::mt19937& rng, const RandomWorldSpec& spec);

/// A uniformly drawn free voxel (by rejection; the grid must have free voxels).
map::VoxelIndex randomFreeVoxel(std::mt19937& rng, const map::VoxelGrid& grid);

/// The 50 m × 50 m × 5 m world at 0.2 m with 520 random boxes, the size of Btraj's simulation.
map::VoxelGrid btrajScaleGrid(std::uint32_t seed);

}  // namespace quadtrack::test
