#include <gtest/gtest.h>

#include "planning/visible_goal.hpp"

namespace quadtrack::planning {
namespace {

using common::AxisBox;

constexpr double kTanHalfFov = 0.75;  // the default tag camera's 74° across its narrow side

// A room with a shelf board at 0.9-1.1 m over x 0.6-1.5: the target on the floor under its
// west edge, the point 0.8 m above the target inside the board.
map::VoxelGrid shelfRoom() {
  map::VoxelGrid grid(AxisBox{Eigen::Vector3d(-1, -1, 0), Eigen::Vector3d(3, 3, 2.5)}, 0.1);
  grid.addBox(AxisBox{Eigen::Vector3d(0.6, -1, 0.9), Eigen::Vector3d(1.5, 3, 1.1)});
  grid.inflate(0.2);
  return grid;
}

const Eigen::Vector3d kTarget(0.85, 1.0, 0.2);

TEST(VisibleGoal, LineOfSightStopsAtObstaclesOnly) {
  const map::VoxelGrid grid = shelfRoom();
  EXPECT_FALSE(lineOfSight(grid, Eigen::Vector3d(1.0, 1.0, 1.6), kTarget));  // through the board
  EXPECT_TRUE(lineOfSight(grid, Eigen::Vector3d(0.3, 1.0, 0.8), kTarget));   // under it, beside
  // Inflation is not an obstacle for the camera's ray: 0.05 m below the board is seen through.
  EXPECT_TRUE(lineOfSight(grid, Eigen::Vector3d(0.85, 1.0, 0.85), kTarget));
  EXPECT_FALSE(lineOfSight(grid, Eigen::Vector3d(0.3, 1.0, 9.0), kTarget));  // outside the map
}

TEST(VisibleGoal, SeesTargetNeedsItBelowAndInTheFieldOfView) {
  const map::VoxelGrid grid = shelfRoom();
  EXPECT_TRUE(seesTarget(grid, Eigen::Vector3d(0.4, 1.0, 0.85), kTarget, kTanHalfFov));  // 0.45 m aside, 0.65 m up
  EXPECT_FALSE(seesTarget(grid, Eigen::Vector3d(0.0, 1.0, 0.8), kTarget, kTanHalfFov));  // 0.85 m aside
  EXPECT_FALSE(seesTarget(grid, Eigen::Vector3d(0.85, 1.0, 0.1), kTarget, kTanHalfFov));  // below it
}

// The relocated goal is free, sees the target, and no free voxel nearer to the wanted
// goal does (checked against every voxel within the radius).
TEST(VisibleGoal, MovesABlockedGoalToTheNearestFreePointThatSeesTheTarget) {
  const map::VoxelGrid grid = shelfRoom();
  const Eigen::Vector3d wanted = kTarget + Eigen::Vector3d(0, 0, 0.8);
  constexpr double kRadius = 1.5;
  ASSERT_FALSE(grid.isFree(grid.worldToIndex(wanted)));
  const std::optional<Eigen::Vector3d> goal = visibleGoal(grid, wanted, kTarget, kTanHalfFov, kRadius);
  ASSERT_TRUE(goal.has_value());
  EXPECT_TRUE(grid.isFree(grid.worldToIndex(*goal)));
  EXPECT_TRUE(seesTarget(grid, *goal, kTarget, kTanHalfFov));
  const double found = (*goal - grid.voxelCenter(grid.worldToIndex(wanted))).norm();
  EXPECT_LE(found, kRadius + 1e-9);
  const map::VoxelIndex centre = grid.worldToIndex(wanted);
  for (int x = 0; x < grid.dims().x(); ++x) {
    for (int y = 0; y < grid.dims().y(); ++y) {
      for (int z = 0; z < grid.dims().z(); ++z) {
        const map::VoxelIndex index(x, y, z);
        const Eigen::Vector3d p = grid.voxelCenter(index);
        if (!grid.isFree(index) || !seesTarget(grid, p, kTarget, kTanHalfFov)) continue;
        EXPECT_GE((p - grid.voxelCenter(centre)).norm(), found - 1e-9) << p.transpose();
      }
    }
  }
}

TEST(VisibleGoal, KeepsAGoalThatSeesTheTarget) {
  const map::VoxelGrid grid = shelfRoom();
  const Eigen::Vector3d wanted = kTarget + Eigen::Vector3d(0, 0, 0.4);  // under the board, free
  const std::optional<Eigen::Vector3d> goal = visibleGoal(grid, wanted, kTarget, kTanHalfFov, 1.5);
  ASSERT_TRUE(goal.has_value());
  EXPECT_EQ(grid.worldToIndex(*goal), grid.worldToIndex(wanted));
}

TEST(VisibleGoal, NoneWhenNothingWithinTheRadiusSeesTheTarget) {
  map::VoxelGrid grid(AxisBox{Eigen::Vector3d(-1, -1, 0), Eigen::Vector3d(3, 3, 2.5)}, 0.1);
  grid.addBox(AxisBox{Eigen::Vector3d(-1, -1, 0.4), Eigen::Vector3d(3, 3, 1.1)});  // a low roof over all of it
  grid.inflate(0.2);
  EXPECT_FALSE(visibleGoal(grid, kTarget + Eigen::Vector3d(0, 0, 1.2), kTarget, kTanHalfFov, 1.0).has_value());
}

}  // namespace
}  // namespace quadtrack::planning
