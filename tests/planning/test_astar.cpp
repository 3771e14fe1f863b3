#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "planning/astar.hpp"
#include "support/random_maps.hpp"
#include "support/reference_dijkstra.hpp"
#include "support/sanitizer.hpp"

namespace quadtrack::planning {
namespace {

using common::AxisBox;
using map::VoxelGrid;
using map::VoxelIndex;

// The path's own checks: endpoints, 26-connectivity, free voxels and free steps, cost.
void expectValidPath(const VoxelGrid& grid, const PathResult& path) {
  ASSERT_TRUE(path.ok()) << path.message;
  ASSERT_GE(path.voxels.size(), 2u);
  ASSERT_EQ(path.points_world.size(), path.voxels.size());
  double cost = 0.0;
  for (std::size_t i = 0; i < path.voxels.size(); ++i) {
    ASSERT_TRUE(grid.isFree(path.voxels[i])) << "voxel " << i << " is blocked";
    if (i == 0) continue;
    ASSERT_TRUE(test::isStepFree(grid, path.voxels[i - 1], path.voxels[i])) << "step " << i;
    cost += grid.resolution() * (path.voxels[i] - path.voxels[i - 1]).cast<double>().norm();
  }
  EXPECT_NEAR(path.cost, cost, 1e-9);
  EXPECT_EQ(path.points_world.front(), path.start_world);
  EXPECT_EQ(path.points_world.back(), path.goal_world);
}

AStarOptions withJumpPoints(bool jump_points) {
  AStarOptions options;
  options.jump_points = jump_points;
  return options;
}

// Both expansion modes, plain A* and jump-point search, must meet every test below.
class AStar : public ::testing::TestWithParam<bool> {
 protected:
  AStarOptions options() const { return withJumpPoints(GetParam()); }
};

INSTANTIATE_TEST_SUITE_P(Modes, AStar, ::testing::Values(false, true),
                         [](const ::testing::TestParamInfo<bool>& info) { return info.param ? "JumpPoints" : "Plain"; });

// Under AddressSanitizer (GCC defines __SANITIZE_ADDRESS__) a trial costs ~10× and this
// test took 78 s of the sanitizer run: a fifth of the random worlds still cycles through
// every size and obstacle pattern (period 12) many times.
constexpr int kTrials = test::kUnderSanitizer ? 100 : 500;

TEST_P(AStar, OptimalAgainstDijkstraOnRandomGrids) {
  std::mt19937 rng(2024);
  int reachable = 0;
  int unreachable = 0;
  AStarPlanner planner(options());
  for (int trial = 0; trial < kTrials; ++trial) {
    test::RandomWorldSpec spec;
    spec.bounds = {Eigen::Vector3d::Zero(), Eigen::Vector3d(3.0 + trial % 3, 3.0, 1.0 + 0.2 * (trial % 4))};
    spec.resolution = 0.1;
    spec.box_count = 3 + trial % 12;
    spec.full_height = trial % 2 == 0;
    spec.radius = 0.1;
    const VoxelGrid grid = test::randomWorldGrid(rng, spec);
    const VoxelIndex start = test::randomFreeVoxel(rng, grid);
    const VoxelIndex goal = test::randomFreeVoxel(rng, grid);
    const double reference = test::referenceShortestPathCost(grid, start, goal);
    const PathResult path = planner.search(grid, grid.voxelCenter(start), grid.voxelCenter(goal));
    if (std::isinf(reference)) {
      EXPECT_EQ(path.status, PathStatus::kUnreachable) << "trial " << trial;
      ++unreachable;
      continue;
    }
    ++reachable;
    expectValidPath(grid, path);
    if (start == goal) continue;
    EXPECT_EQ(path.voxels.front(), start);
    EXPECT_EQ(path.voxels.back(), goal);
    // A* minimises fixed-point step costs (2^-20 of a voxel edge, rounded to within half
    // of that): its path may exceed the true optimum by one rounding per step of either
    // path, and the optimal path has at most reference / resolution steps.
    const double steps = static_cast<double>(path.voxels.size()) + reference / spec.resolution;
    const double rounding = steps * spec.resolution * std::ldexp(1.0, -21);
    EXPECT_NEAR(path.cost, reference, rounding + 1e-12 * reference) << "trial " << trial;
  }
  // The generator must exercise both outcomes for the test to mean anything.
  // (500 worlds: > 300 reachable, > 5 unreachable; the first 100: 96 and 4.)
  EXPECT_GT(reachable, 3 * kTrials / 5);
  EXPECT_GT(unreachable, kTrials / 100);
}

TEST_P(AStar, StraightLineInFreeSpaceAndFewBends) {
  VoxelGrid grid(AxisBox{Eigen::Vector3d::Zero(), Eigen::Vector3d(5, 5, 3)}, 0.1);
  grid.inflate(0.2);
  AStarPlanner planner(options());
  const PathResult straight = planner.search(grid, {0.55, 2.55, 1.55}, {4.05, 2.55, 1.55});
  expectValidPath(grid, straight);
  EXPECT_EQ(straight.voxels.size(), 36u);
  EXPECT_NEAR(straight.cost, 3.5, 1e-9);
  // The heuristic is exact here: plain A* expands only the 35 voxels of the line before
  // the goal; jump-point search only the ends of its runs of max_jump_steps along it.
  const auto run = static_cast<std::size_t>(options().max_jump_steps);
  EXPECT_EQ(straight.expansions, GetParam() ? (35u + run - 1) / run : 35u);

  const PathResult oblique = planner.search(grid, {0.55, 0.55, 0.55}, {4.05, 2.05, 1.05});
  expectValidPath(grid, oblique);
  int bends = 0;
  for (std::size_t i = 2; i < oblique.voxels.size(); ++i) {
    if (oblique.voxels[i] - oblique.voxels[i - 1] != oblique.voxels[i - 1] - oblique.voxels[i - 2]) ++bends;
  }
  // Optimal 3D octile paths need at most two bends (3D diagonal, 2D diagonal, straight).
  EXPECT_LE(bends, 2);
}

TEST_P(AStar, BlockedEndpointsAreMovedAndReported) {
  VoxelGrid grid(AxisBox{Eigen::Vector3d::Zero(), Eigen::Vector3d(4, 2, 2)}, 0.1);
  grid.addBox(AxisBox{Eigen::Vector3d(1.9, 0, 0), Eigen::Vector3d(2.1, 2, 0.8)});
  grid.inflate(0.2);
  AStarPlanner planner(options());
  // Both ends 0.05 m above the floor, inside its 0.2 m inflation.
  const PathResult path = planner.search(grid, {0.55, 1.05, 0.05}, {3.55, 1.05, 0.05});
  expectValidPath(grid, path);
  EXPECT_TRUE(path.start_moved);
  EXPECT_TRUE(path.goal_moved);
  EXPECT_NEAR(path.start_world.z(), 0.25, 1e-9);
  EXPECT_NE(path.message.find("start was blocked"), std::string::npos) << path.message;
  // Over the wall: the path climbs above 0.8 + 0.2 m.
  double top = 0.0;
  for (const Eigen::Vector3d& p : path.points_world) top = std::max(top, p.z());
  EXPECT_GT(top, 1.0);

  AStarOptions tight = options();
  tight.endpoint_search_radius = 0.1;
  AStarPlanner tight_planner(tight);
  EXPECT_EQ(tight_planner.search(grid, {2.0, 1.0, 0.4}, {3.5, 1.0, 1.0}).status, PathStatus::kStartBlocked);
  EXPECT_EQ(tight_planner.search(grid, {3.5, 1.0, 1.0}, {2.0, 1.0, 0.4}).status, PathStatus::kGoalBlocked);
}

TEST_P(AStar, ReportsUnreachableOutsideAndBudget) {
  VoxelGrid grid(AxisBox{Eigen::Vector3d::Zero(), Eigen::Vector3d(4, 2, 2)}, 0.1);
  grid.addBox(AxisBox{Eigen::Vector3d(1.9, 0, 0), Eigen::Vector3d(2.1, 2, 2)});  // wall from side to side
  grid.inflate(0.2);
  AStarPlanner planner(options());
  const PathResult none = planner.search(grid, {0.5, 1.0, 1.0}, {3.5, 1.0, 1.0});
  EXPECT_EQ(none.status, PathStatus::kUnreachable);
  EXPECT_TRUE(none.voxels.empty());
  EXPECT_EQ(planner.search(grid, {-1.0, 1.0, 1.0}, {0.5, 1.0, 1.0}).status, PathStatus::kStartOutsideMap);
  EXPECT_EQ(planner.search(grid, {0.5, 1.0, 1.0}, {0.5, 1.0, 9.0}).status, PathStatus::kGoalOutsideMap);
  EXPECT_EQ(planner.search(grid, {NAN, 1.0, 1.0}, {0.5, 1.0, 1.0}).status, PathStatus::kInvalidInput);

  // Around the end of a wall: one expansion fewer than the search needs runs out.
  VoxelGrid gap(AxisBox{Eigen::Vector3d::Zero(), Eigen::Vector3d(4, 2, 2)}, 0.1);
  gap.addBox(AxisBox{Eigen::Vector3d(1.9, 0, 0), Eigen::Vector3d(2.1, 1.4, 2)});
  gap.inflate(0.2);
  const PathResult around = planner.search(gap, {0.5, 0.5, 1.0}, {3.5, 0.5, 1.0});
  ASSERT_TRUE(around.ok());
  ASSERT_GE(around.expansions, 2u);
  AStarOptions budget = options();
  budget.max_expansions = around.expansions - 1;
  AStarPlanner small(budget);
  EXPECT_EQ(small.search(gap, {0.5, 0.5, 1.0}, {3.5, 0.5, 1.0}).status, PathStatus::kBudgetExhausted);
  budget.max_expansions = around.expansions;
  EXPECT_EQ(AStarPlanner(budget).search(gap, {0.5, 0.5, 1.0}, {3.5, 0.5, 1.0}).status, PathStatus::kOk);
  AStarOptions invalid;
  invalid.endpoint_search_radius = -1.0;
  std::string error;
  EXPECT_FALSE(invalid.isValid(&error));
  EXPECT_NE(error.find("endpoint_search_radius"), std::string::npos);
  AStarOptions no_runs = options();
  no_runs.max_jump_steps = 0;
  EXPECT_FALSE(no_runs.isValid(&error));
  EXPECT_NE(error.find("max_jump_steps"), std::string::npos);
  EXPECT_EQ(AStarPlanner(invalid).search(grid, {0.5, 1, 1}, {1.5, 1, 1}).status, PathStatus::kInvalidInput);
}

TEST_P(AStar, NoCornerCuttingBetweenDiagonalBlocks) {
  // Two voxels blocked diagonally: the diagonal step between the free pair is forbidden.
  VoxelGrid grid(AxisBox{Eigen::Vector3d::Zero(), Eigen::Vector3d(0.2, 0.2, 0.1)}, 0.1);
  grid.addBox(AxisBox{Eigen::Vector3d(0.1, 0, 0), Eigen::Vector3d(0.2, 0.1, 0.1)});
  grid.addBox(AxisBox{Eigen::Vector3d(0, 0.1, 0), Eigen::Vector3d(0.1, 0.2, 0.1)});
  grid.inflate(0.0);
  AStarPlanner planner(options());
  EXPECT_EQ(planner.search(grid, {0.05, 0.05, 0.05}, {0.15, 0.15, 0.05}).status, PathStatus::kUnreachable);
}

TEST_P(AStar, RepeatedSearchesGiveIdenticalResults) {
  std::mt19937 rng(5);
  const VoxelGrid grid = test::randomWorldGrid(rng, test::RandomWorldSpec{});
  AStarPlanner planner(options());
  const Eigen::Vector3d a = grid.voxelCenter(test::randomFreeVoxel(rng, grid));
  const Eigen::Vector3d b = grid.voxelCenter(test::randomFreeVoxel(rng, grid));
  const PathResult first = planner.search(grid, a, b);
  for (int i = 0; i < 5; ++i) {
    const PathResult again = planner.search(grid, a, b);
    EXPECT_EQ(again.status, first.status);
    EXPECT_EQ(again.voxels, first.voxels);
  }
}

}  // namespace
}  // namespace quadtrack::planning
