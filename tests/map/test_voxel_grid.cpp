#include <gtest/gtest.h>

#include <limits>
#include <random>
#include <stdexcept>

#include "map/voxel_grid.hpp"
#include "support/random_maps.hpp"

namespace quadtrack::map {
namespace {

using common::AxisBox;

// Distance between two closed boxes, computed independently of VoxelGrid.
double boxDistance(const AxisBox& a, const AxisBox& b) {
  const Eigen::Vector3d gap = (a.min - b.max).cwiseMax(b.min - a.max).cwiseMax(0.0);
  return gap.norm();
}

// The cube of a voxel, recomputed from the grid's definition.
AxisBox cellOf(const VoxelGrid& grid, const VoxelIndex& v) {
  const Eigen::Vector3d min = grid.bounds().min + v.cast<double>() * grid.resolution();
  return {min, min + Eigen::Vector3d::Constant(grid.resolution())};
}

TEST(VoxelGrid, DimensionsIndexingAndConversions) {
  VoxelGrid grid(AxisBox{Eigen::Vector3d(-1, -2, 0), Eigen::Vector3d(1, 2, 1.05)}, 0.1);
  EXPECT_EQ(grid.dims(), Eigen::Vector3i(20, 40, 11));  // 1.05 / 0.1 rounds up
  EXPECT_EQ(grid.voxelCount(), 20u * 40u * 11u);
  EXPECT_EQ(*grid.indexOf(Eigen::Vector3d(-1, -2, 0)), VoxelIndex(0, 0, 0));
  EXPECT_EQ(*grid.indexOf(Eigen::Vector3d(0.05, 0.0, 0.5)), VoxelIndex(10, 20, 5));
  EXPECT_FALSE(grid.indexOf(Eigen::Vector3d(1.01, 0, 0.5)).has_value());
  EXPECT_FALSE(grid.indexOf(Eigen::Vector3d(0, 0, -0.01)).has_value());
  EXPECT_FALSE(grid.indexOf(Eigen::Vector3d(NAN, 0, 0)).has_value());
  EXPECT_TRUE(grid.voxelCenter(VoxelIndex(10, 20, 5)).isApprox(Eigen::Vector3d(0.05, 0.05, 0.55)));
  for (const std::size_t linear : {0ul, 1ul, 12345ul, grid.voxelCount() - 1}) {
    EXPECT_EQ(grid.linearIndex(grid.fromLinear(linear)), linear);
  }
  // The top layer reaches past bounds.max.z: occupied; queries outside count as occupied.
  EXPECT_TRUE(grid.isOccupied(VoxelIndex(5, 5, 10)));
  EXPECT_FALSE(grid.isOccupied(VoxelIndex(5, 5, 9)));
  EXPECT_TRUE(grid.isOccupied(VoxelIndex(-1, 5, 5)));
  EXPECT_FALSE(grid.isFree(VoxelIndex(20, 5, 5)));
  EXPECT_THROW(VoxelGrid(AxisBox{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 1, 1)}, 0.1), std::invalid_argument);
  EXPECT_THROW(VoxelGrid(AxisBox{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 1, 1)}, 0.0), std::invalid_argument);
  EXPECT_THROW(VoxelGrid(AxisBox{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1e6, 1e6, 1e6)}, 0.01), std::invalid_argument);
}

TEST(VoxelGrid, BoxOccupancyUsesOverlapWithVolume) {
  VoxelGrid grid(AxisBox{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(2, 2, 2)}, 0.5);
  grid.addBox(AxisBox{Eigen::Vector3d(0.5, 0.5, 0.5), Eigen::Vector3d(1.0, 1.0, 1.0)});
  EXPECT_TRUE(grid.isOccupied(VoxelIndex(1, 1, 1)));
  EXPECT_EQ(grid.occupiedCount(), 1u);  // faces on voxel boundaries do not occupy neighbours
  grid.inflate(0.0);
  EXPECT_EQ(grid.blockedCount(), 1u);
  EXPECT_FALSE(grid.isFree(VoxelIndex(1, 1, 1)));
  EXPECT_TRUE(grid.isFree(VoxelIndex(2, 1, 1)));
}

// Blocked exactly when the voxel's cube comes closer than the radius to an obstacle or to
// the outside of the bounds; checked against brute force on random worlds.
TEST(VoxelGrid, InflationMatchesBruteForceDistance) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 40; ++trial) {
    test::RandomWorldSpec spec;
    spec.bounds = {Eigen::Vector3d(-0.3, 0.1, 0.0), Eigen::Vector3d(2.7, 2.3, 1.45)};
    spec.resolution = 0.1 + 0.05 * (trial % 3);
    spec.box_count = 1 + trial % 5;
    spec.min_box_edge = 0.05;  // thinner than a voxel too
    spec.radius = 0.03 * (trial % 11);
    const std::vector<AxisBox> boxes = test::randomBoxes(rng, spec);
    VoxelGrid grid(spec.bounds, spec.resolution);
    for (const AxisBox& box : boxes) grid.addBox(box);
    grid.inflate(spec.radius);
    for (std::size_t linear = 0; linear < grid.voxelCount(); ++linear) {
      const VoxelIndex v = grid.fromLinear(linear);
      const AxisBox cell = cellOf(grid, v);
      double clearance = std::min((cell.min - spec.bounds.min).minCoeff(), (spec.bounds.max - cell.max).minCoeff());
      bool occupied = clearance < -1e-9;
      for (const AxisBox& box : boxes) {
        clearance = std::min(clearance, boxDistance(cell, box));
        const AxisBox overlap = cell.intersection(box);
        occupied = occupied || (overlap.isValid() && (overlap.size().array() > 1e-9).all());
      }
      const bool blocked = occupied || clearance < spec.radius - 1e-9;
      ASSERT_EQ(grid.isFree(v), !blocked) << "trial " << trial << " voxel " << v.transpose() << " clearance " << clearance;
      ASSERT_EQ(grid.isOccupied(v), occupied) << "trial " << trial << " voxel " << v.transpose();
    }
  }
}

// Points and boxes together, points inside voxels that boxes already occupy included: a
// point obstacle is its whole voxel cube, and blocks every voxel closer than the radius.
TEST(VoxelGrid, MixedPointsAndBoxesMatchBruteForce) {
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    test::RandomWorldSpec spec;
    spec.bounds = {Eigen::Vector3d(0.0, 0.0, 0.0), Eigen::Vector3d(2.05, 1.6, 1.05)};
    spec.resolution = 0.1;
    spec.box_count = 3;
    spec.min_box_edge = 0.02;
    spec.radius = 0.05 + 0.04 * (trial % 5);
    const std::vector<AxisBox> boxes = test::randomBoxes(rng, spec);
    std::vector<Eigen::Vector3d> points;
    for (const AxisBox& box : boxes) points.push_back(box.min + Eigen::Vector3d::Constant(0.005));  // in box voxels
    for (int i = 0; i < 6; ++i) points.emplace_back(unit(rng) * 2.05, unit(rng) * 1.6, unit(rng) * 1.05);
    VoxelGrid grid(spec.bounds, spec.resolution);
    for (const AxisBox& box : boxes) grid.addBox(box);
    grid.addPoints(points);
    grid.inflate(spec.radius);
    std::vector<AxisBox> point_cells;
    for (const Eigen::Vector3d& p : points) {
      if (const auto v = grid.indexOf(p)) point_cells.push_back(cellOf(grid, *v));
    }
    for (std::size_t linear = 0; linear < grid.voxelCount(); ++linear) {
      const VoxelIndex v = grid.fromLinear(linear);
      const AxisBox cell = cellOf(grid, v);
      double clearance = std::min((cell.min - spec.bounds.min).minCoeff(), (spec.bounds.max - cell.max).minCoeff());
      for (const AxisBox& box : boxes) clearance = std::min(clearance, boxDistance(cell, box));
      for (const AxisBox& point_cell : point_cells) clearance = std::min(clearance, boxDistance(cell, point_cell));
      ASSERT_EQ(grid.isFree(v), clearance >= spec.radius - 1e-9) << "trial " << trial << " voxel " << v.transpose();
    }
  }
}

TEST(VoxelGrid, ClearMeansTheWholeNeighbourhoodIsFree) {
  std::mt19937 rng(31);
  const VoxelGrid grid = test::randomWorldGrid(rng, test::RandomWorldSpec{});
  std::size_t clear = 0;
  for (std::size_t linear = 0; linear < grid.voxelCount(); ++linear) {
    const VoxelIndex v = grid.fromLinear(linear);
    const bool expected = grid.isRangeFree(v - VoxelIndex::Ones(), v + VoxelIndex::Ones());
    ASSERT_EQ(grid.isClearLinear(linear), expected) << v.transpose();
    clear += expected ? 1 : 0;
  }
  EXPECT_GT(clear, 0u);
}

TEST(VoxelGrid, ReinflationAndBoxesAddedAfterInflation) {
  VoxelGrid grid(AxisBox{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(4, 4, 2)}, 0.1);
  grid.inflate(0.3);
  const std::size_t walls_only = grid.blockedCount();
  grid.addBox(AxisBox{Eigen::Vector3d(2, 2, 0), Eigen::Vector3d(2.2, 2.2, 2)});  // uses the current radius
  const std::size_t with_box = grid.blockedCount();
  EXPECT_GT(with_box, walls_only);
  grid.inflate(0.1);
  EXPECT_LT(grid.blockedCount(), with_box);
  grid.inflate(0.3);
  EXPECT_EQ(grid.blockedCount(), with_box);
  EXPECT_THROW(grid.inflate(-1.0), std::invalid_argument);
}

TEST(VoxelGrid, PointObstaclesBlockTheirVoxelNeighbourhood) {
  VoxelGrid grid(AxisBox{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(2, 2, 2)}, 0.1);
  grid.inflate(0.25);
  const std::size_t before = grid.blockedCount();
  const std::vector<Eigen::Vector3d> points{{1.05, 1.05, 1.05}, {1.06, 1.04, 1.01}, {5, 5, 5}};
  EXPECT_EQ(grid.addPoints(points), 2u);  // one outside the grid
  EXPECT_EQ(grid.occupiedCount(), 1u);  // both points fall in one voxel
  const VoxelIndex centre(10, 10, 10);
  EXPECT_TRUE(grid.isOccupied(centre));
  // The centre voxel's cube is the obstacle: offsets whose cube is closer than 0.25 m.
  std::size_t expected_new = 0;
  for (int dz = -4; dz <= 4; ++dz) {
    for (int dy = -4; dy <= 4; ++dy) {
      for (int dx = -4; dx <= 4; ++dx) {
        const Eigen::Array3d gap = (Eigen::Array3d(std::abs(dx), std::abs(dy), std::abs(dz)) - 1.0).max(0.0) * 0.1;
        const bool near = gap.matrix().norm() < 0.25 - 1e-9;
        EXPECT_EQ(grid.isFree(centre + VoxelIndex(dx, dy, dz)), !near) << dx << " " << dy << " " << dz;
        expected_new += near ? 1 : 0;
      }
    }
  }
  EXPECT_EQ(grid.blockedCount(), before + expected_new);
}

TEST(VoxelGrid, NearestFreeFindsTheClosestWithinRadius) {
  VoxelGrid grid(AxisBox{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(3, 3, 3)}, 0.1);
  grid.addBox(AxisBox{Eigen::Vector3d(1, 1, 1), Eigen::Vector3d(2, 2, 2)});
  grid.inflate(0.0);
  const VoxelIndex inside(12, 15, 15);  // 0.25 m from the face x = 1
  const std::optional<VoxelIndex> free = grid.nearestFree(inside, 0.5);
  ASSERT_TRUE(free.has_value());
  EXPECT_EQ(*free, VoxelIndex(9, 15, 15));
  EXPECT_FALSE(grid.nearestFree(VoxelIndex(15, 15, 15), 0.4).has_value());  // centre, 0.5 m deep
  EXPECT_EQ(*grid.nearestFree(VoxelIndex(5, 5, 5), 0.1), VoxelIndex(5, 5, 5));
  EXPECT_EQ(*grid.nearestFree(inside, 1e300), VoxelIndex(9, 15, 15));  // huge radii are clamped
  // Brute force over every voxel: the nearest free centre, whatever the shell order.
  for (const VoxelIndex& from : {VoxelIndex(11, 11, 11), VoxelIndex(13, 18, 12), VoxelIndex(19, 10, 14)}) {
    std::int64_t best = std::numeric_limits<std::int64_t>::max();
    for (std::size_t linear = 0; linear < grid.voxelCount(); ++linear) {
      if (grid.isFreeLinear(linear)) best = std::min<std::int64_t>(best, (grid.fromLinear(linear) - from).squaredNorm());
    }
    const std::optional<VoxelIndex> found = grid.nearestFree(from, 1.0);
    ASSERT_TRUE(found.has_value());
    EXPECT_EQ((*found - from).squaredNorm(), best) << from.transpose();
  }
}

TEST(VoxelGrid, RangeBoxIsTheUnionOfTheVoxelCubes) {
  VoxelGrid grid(AxisBox{Eigen::Vector3d(-1, 0, 0), Eigen::Vector3d(1, 1, 1)}, 0.25);
  const AxisBox box = grid.rangeBox(VoxelIndex(1, 0, 2), VoxelIndex(2, 3, 2));
  EXPECT_TRUE(box.min.isApprox(Eigen::Vector3d(-0.75, 0.0, 0.5)));
  EXPECT_TRUE(box.max.isApprox(Eigen::Vector3d(-0.25, 1.0, 0.75)));
  EXPECT_TRUE(grid.isRangeFree(VoxelIndex(0, 0, 0), VoxelIndex(7, 3, 3)));
  EXPECT_FALSE(grid.isRangeFree(VoxelIndex(0, 0, 0), VoxelIndex(8, 3, 3)));
}

}  // namespace
}  // namespace quadtrack::map
