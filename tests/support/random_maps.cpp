#include "support/random_maps.hpp"

namespace quadtrack::test {

std::vector<common::AxisBox> randomBoxes(std::mt19937& rng, const RandomWorldSpec& spec) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const Eigen::Vector3d size = spec.bounds.size();
  std::vector<common::AxisBox> boxes;
  for (int i = 0; i < spec.box_count; ++i) {
    Eigen::Vector3d edge;
    edge.x() = spec.min_box_edge + unit(rng) * (spec.max_box_edge - spec.min_box_edge);
    edge.y() = spec.min_box_edge + unit(rng) * (spec.max_box_edge - spec.min_box_edge);
    edge.z() = spec.full_height ? size.z() : (0.2 + 0.8 * unit(rng)) * size.z();
    Eigen::Vector3d min = spec.bounds.min + Eigen::Vector3d(unit(rng) * size.x(), unit(rng) * size.y(), 0.0);
    if (!spec.full_height && unit(rng) < 0.3) min.z() += unit(rng) * (size.z() - edge.z());  // some hang in the air
    boxes.push_back({min, min + edge});
  }
  return boxes;
}

map::VoxelGrid randomWorldGrid(std::mt19937& rng, const RandomWorldSpec& spec) {
  map::VoxelGrid grid(spec.bounds, spec.resolution);
  for (const common::AxisBox& box : randomBoxes(rng, spec)) grid.addBox(box);
  grid.inflate(spec.radius);
  return grid;
}

map::VoxelIndex randomFreeVoxel(std::mt19937& rng, const map::VoxelGrid& grid) {
  std::uniform_int_distribution<std::size_t> pick(0, grid.voxelCount() - 1);
  for (;;) {
    const std::size_t linear = pick(rng);
    if (grid.isFreeLinear(linear)) return grid.fromLinear(linear);
  }
}

map::VoxelGrid btrajScaleGrid(std::uint32_t seed) {
  std::mt19937 rng(seed);
  RandomWorldSpec spec;
  spec.bounds = {Eigen::Vector3d(-25.0, -25.0, 0.0), Eigen::Vector3d(25.0, 25.0, 5.0)};
  spec.resolution = 0.2;
  spec.box_count = 520;
  spec.min_box_edge = 0.4;
  spec.max_box_edge = 1.6;
  spec.radius = 0.2;
  return randomWorldGrid(rng, spec);
}

}  // namespace quadtrack::test
