#include <gtest/gtest.h>

#include <random>

#include "common/input_error.hpp"
#include "planning/astar.hpp"
#include "planning/corridor.hpp"
#include "planning/corridor_json.hpp"
#include "scenario/scenario.hpp"
#include "support/random_maps.hpp"
#include "support/sanitizer.hpp"

namespace quadtrack::planning {
namespace {

using common::AxisBox;
using map::VoxelGrid;
using map::VoxelIndex;

map::VoxelGrid scenarioGrid(const scenario::Scenario& s) {
  VoxelGrid grid(s.world.bounds, s.world.resolution);
  for (const AxisBox& box : s.world.obstacles) grid.addBox(box);
  grid.inflate(s.uav.radius);
  return grid;
}

// The invariants the QP relies on (eq. 17): checked voxel by voxel, not trusted.
void expectValidCorridor(const VoxelGrid& grid, const PathResult& path, const Corridor& corridor, int trial) {
  const std::vector<CorridorBox>& boxes = corridor.boxes;
  ASSERT_FALSE(boxes.empty());
  for (std::size_t k = 0; k < boxes.size(); ++k) {
    const CorridorBox& box = boxes[k];
    for (int z = box.lo.z(); z <= box.hi.z(); ++z) {
      for (int y = box.lo.y(); y <= box.hi.y(); ++y) {
        for (int x = box.lo.x(); x <= box.hi.x(); ++x) {
          ASSERT_TRUE(grid.isFree(VoxelIndex(x, y, z))) << "trial " << trial << " cube " << k;
        }
      }
    }
    const AxisBox expected = grid.rangeBox(box.lo, box.hi);
    EXPECT_TRUE(box.box.min.isApprox(expected.min) && box.box.max.isApprox(expected.max));
    ASSERT_LT(box.path_begin, box.path_end);
    for (std::size_t i = box.path_begin; i < box.path_end; ++i) {
      ASSERT_TRUE(box.box.contains(path.points_world[i], 1e-9)) << "trial " << trial << " cube " << k << " point " << i;
    }
    if (k == 0) {
      EXPECT_EQ(box.path_begin, 0u);
      continue;
    }
    EXPECT_EQ(box.path_begin, boxes[k - 1].path_end);
    // Consecutive cubes overlap with volume, and the overlap holds a path point.
    const AxisBox overlap = box.box.intersection(boxes[k - 1].box);
    ASSERT_TRUE(overlap.isValid()) << "trial " << trial << " cubes " << k - 1 << ", " << k;
    EXPECT_GT(overlap.size().minCoeff(), 0.5 * grid.resolution());
    EXPECT_TRUE(overlap.contains(path.points_world[box.path_begin - 1], 1e-9));
    // No cube lies inside its neighbour.
    EXPECT_FALSE(boxes[k - 1].box.contains(box.box, 1e-12));
    EXPECT_FALSE(box.box.contains(boxes[k - 1].box, 1e-12));
  }
  EXPECT_EQ(boxes.back().path_end, path.points_world.size());
  EXPECT_TRUE(boxes.front().box.contains(path.start_world, 1e-9));
  EXPECT_TRUE(boxes.back().box.contains(path.goal_world, 1e-9));
  // The union holds the whole polyline, not only its vertices.
  for (std::size_t i = 1; i < path.points_world.size(); ++i) {
    for (double s = 0.0; s <= 1.0; s += 0.125) {
      const Eigen::Vector3d p = (1.0 - s) * path.points_world[i - 1] + s * path.points_world[i];
      bool covered = false;
      for (const CorridorBox& box : boxes) covered = covered || box.box.contains(p, 1e-9);
      ASSERT_TRUE(covered) << "trial " << trial << " segment " << i;
    }
  }
}

// Under AddressSanitizer (see test_astar.cpp) 240 maps, one full period of the
// size, resolution, obstacle, radius and box-size patterns (4, 2, 16, 3, 5), instead of 1000.
constexpr int kMaps = test::kUnderSanitizer ? 240 : 1000;

TEST(Corridor, PropertiesHoldOnRandomMaps) {
  std::mt19937 rng(99);
  AStarPlanner planner;
  int checked = 0;
  for (int trial = 0; trial < kMaps; ++trial) {
    test::RandomWorldSpec spec;
    spec.bounds = {Eigen::Vector3d::Zero(), Eigen::Vector3d(4.0 + trial % 4, 4.0, 2.0)};
    spec.resolution = trial % 2 == 0 ? 0.1 : 0.2;
    spec.box_count = 4 + trial % 16;
    spec.full_height = trial % 3 == 0;
    spec.radius = 0.1 + 0.05 * (trial % 3);
    const VoxelGrid grid = test::randomWorldGrid(rng, spec);
    const PathResult path = planner.search(grid, grid.voxelCenter(test::randomFreeVoxel(rng, grid)),
                                           grid.voxelCenter(test::randomFreeVoxel(rng, grid)));
    if (!path.ok()) continue;
    CorridorOptions options;
    options.max_box_size = 0.6 + 0.4 * (trial % 5);
    const CorridorResult corridor = buildCorridor(grid, path.voxels, options);
    ASSERT_TRUE(corridor.ok()) << corridor.message;
    expectValidCorridor(grid, path, corridor.corridor, trial);
    for (const CorridorBox& box : corridor.corridor.boxes) {
      // A seed may hold two voxels even where max_box_size allows one.
      const int allowed = std::max(2, static_cast<int>(options.max_box_size / spec.resolution + 1e-9));
      EXPECT_LE((box.hi - box.lo).maxCoeff() + 1, allowed);
    }
    ++checked;
  }
  EXPECT_GT(checked, 4 * kMaps / 5);  // 228 of the first 240 have a path
}

TEST(Corridor, CubesGrowUntilTheyTouchObstacles) {
  VoxelGrid grid(AxisBox{Eigen::Vector3d::Zero(), Eigen::Vector3d(4, 4, 2)}, 0.1);
  grid.addBox(AxisBox{Eigen::Vector3d(2.5, 0, 0), Eigen::Vector3d(2.7, 4, 2)});
  grid.inflate(0.2);
  const std::vector<VoxelIndex> path{{10, 20, 10}};
  CorridorOptions options;
  options.max_box_size = 10.0;
  const CorridorResult corridor = buildCorridor(grid, path, options);
  ASSERT_TRUE(corridor.ok());
  ASSERT_EQ(corridor.corridor.boxes.size(), 1u);
  const AxisBox& box = corridor.corridor.boxes[0].box;
  // Free space for the UAV centre: 0.2 m from the walls, floor and ceiling, and from the obstacle.
  EXPECT_TRUE(box.min.isApprox(Eigen::Vector3d(0.2, 0.2, 0.2)));
  EXPECT_TRUE(box.max.isApprox(Eigen::Vector3d(2.3, 3.8, 1.8)));
  // Growing faces in turn keeps a size-limited cube centred on its seed.
  options.max_box_size = 0.5;
  const CorridorResult limited = buildCorridor(grid, path, options);
  ASSERT_TRUE(limited.ok());
  const AxisBox& small = limited.corridor.boxes[0].box;
  EXPECT_TRUE(small.size().isApprox(Eigen::Vector3d::Constant(0.5)));
  EXPECT_LT((small.center() - grid.voxelCenter(path[0])).norm(), 0.1);
}

// A cube held by its neighbour is dropped and its path piece handed over. With cubes of at
// most one voxel the seed pair of the second cube holds the first cube.
TEST(Corridor, ContainedCubesAreRemoved) {
  VoxelGrid grid(AxisBox{Eigen::Vector3d::Zero(), Eigen::Vector3d(2, 2, 2)}, 0.1);
  grid.inflate(0.2);
  CorridorOptions options;
  options.max_box_size = 0.1;
  const CorridorResult corridor = buildCorridor(grid, {{5, 5, 5}, {6, 5, 5}, {7, 5, 5}}, options);
  ASSERT_TRUE(corridor.ok());
  ASSERT_EQ(corridor.corridor.boxes.size(), 2u);
  EXPECT_EQ(corridor.corridor.boxes[0].lo, VoxelIndex(5, 5, 5));
  EXPECT_EQ(corridor.corridor.boxes[0].hi, VoxelIndex(6, 5, 5));
  EXPECT_EQ(corridor.corridor.boxes[0].path_begin, 0u);
  EXPECT_EQ(corridor.corridor.boxes[0].path_end, 2u);
  EXPECT_EQ(corridor.corridor.boxes[1].path_begin, 2u);
  EXPECT_EQ(corridor.corridor.boxes[1].lo, VoxelIndex(6, 5, 5));
}

TEST(Corridor, HugeSizeLimitsAreClampedToTheGrid) {
  VoxelGrid grid(AxisBox{Eigen::Vector3d::Zero(), Eigen::Vector3d(2, 2, 2)}, 0.1);
  grid.inflate(0.2);
  CorridorOptions options;
  options.max_box_size = 1e10;
  const CorridorResult corridor = buildCorridor(grid, {{5, 5, 5}}, options);
  ASSERT_TRUE(corridor.ok());
  EXPECT_TRUE(corridor.corridor.boxes[0].box.min.isApprox(Eigen::Vector3d::Constant(0.2)));
  EXPECT_TRUE(corridor.corridor.boxes[0].box.max.isApprox(Eigen::Vector3d::Constant(1.8)));
}

TEST(Corridor, RejectsBadPaths) {
  VoxelGrid grid(AxisBox{Eigen::Vector3d::Zero(), Eigen::Vector3d(2, 2, 2)}, 0.1);
  grid.inflate(0.2);
  EXPECT_EQ(buildCorridor(grid, {}).status, CorridorStatus::kInvalidInput);
  EXPECT_EQ(buildCorridor(grid, {{0, 0, 0}}).status, CorridorStatus::kPathBlocked);
  EXPECT_EQ(buildCorridor(grid, {{5, 5, 5}, {8, 5, 5}}).status, CorridorStatus::kInvalidInput);
  CorridorOptions bad;
  bad.max_box_size = 0.0;
  EXPECT_EQ(buildCorridor(grid, {{5, 5, 5}}, bad).status, CorridorStatus::kInvalidInput);
}

// Paper section V-C: the UAV may not pass the hole the UGV drives through: it goes around.
TEST(Corridor, PaperObstaclesGoesAroundTheWall) {
  const scenario::Scenario s = scenario::loadBuiltinScenario("paper_obstacles");
  const VoxelGrid grid = scenarioGrid(s);
  for (double y = -0.5; y <= 0.5; y += 0.05) {
    for (double z = 0.0; z < 0.4; z += 0.05) {
      const std::optional<VoxelIndex> v = grid.indexOf({4.15, y, z});
      ASSERT_TRUE(v.has_value());
      EXPECT_FALSE(grid.isFree(*v)) << "the hole is passable at y=" << y << " z=" << z;
    }
  }
  AStarPlanner planner;
  const PathResult path = planner.search(grid, s.uav.start_position, {8.0, 0.0, 1.0});
  ASSERT_TRUE(path.ok()) << path.message;
  bool around = false;
  for (const Eigen::Vector3d& p : path.points_world) {
    if (p.x() > 3.8 && p.x() < 4.5) around = around || std::abs(p.y()) > 2.0;
  }
  EXPECT_TRUE(around);
  const CorridorResult corridor = buildCorridor(grid, path.voxels);
  ASSERT_TRUE(corridor.ok());
  expectValidCorridor(grid, path, corridor.corridor, -1);
}

TEST(Corridor, JsonRoundTrip) {
  Corridor corridor;
  CorridorBox box;
  box.box = {Eigen::Vector3d(0.1, 0.2, 0.3), Eigen::Vector3d(1.5, 2.25, 3.125)};
  box.path_begin = 0;
  box.path_end = 7;
  corridor.boxes = {box, box};
  corridor.boxes[1].path_begin = 7;
  corridor.boxes[1].path_end = 9;
  const Corridor back = corridorFromJson(nlohmann::json::parse(corridorToJson(corridor).dump()));
  ASSERT_EQ(back.boxes.size(), 2u);
  EXPECT_EQ(back.boxes[1].box.max, box.box.max);
  EXPECT_EQ(back.boxes[1].path_begin, 7u);
  EXPECT_EQ(back.boxes[1].path_end, 9u);
  EXPECT_THROW(corridorFromJson(nlohmann::json::parse(R"([{"min": [0, 0], "max": [1, 1, 1]}])")), common::InputError);
  EXPECT_THROW(corridorFromJson(nlohmann::json::parse(R"([{"min": [2, 0, 0], "max": [1, 1, 1]}])")), common::InputError);
  EXPECT_THROW(corridorFromJson(nlohmann::json::parse(R"({"boxes": 1})")), common::InputError);
}

}  // namespace
}  // namespace quadtrack::planning
