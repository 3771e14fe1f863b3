#include <gtest/gtest.h>

#include <cmath>

#include "scenario/scenario.hpp"
#include "support/scenario_files.hpp"
#include "system/planning_map.hpp"

namespace quadtrack::system {
namespace {

TEST(TagFootprintRadius, IsTheCameraDiscLessTheTagsHalfDiagonal) {
  // 2 m up at tan 0.5: a 1 m disc; a tag of 0.2·√2 m has 0.2 m of half diagonal.
  EXPECT_NEAR(tagFootprintRadius(2.0, 0.5, 0.2 * std::sqrt(2.0)), 0.8, 1e-12);
  EXPECT_EQ(tagFootprintRadius(0.2, 0.5, 0.3), 0.0);  // the tag does not fit
}

TEST(FlyableRoom, IsTheBoundsLessTheRadiusAndAVoxel) {
  const scenario::Scenario scenario = scenario::parseScenario(test::paperObstaclesText(), "test.yaml");
  const common::AxisBox room = flyableRoom(scenario);
  // paper_obstacles: bounds (-1, -3.5, 0)-(10, 3.5, 2.5), radius 0.2 m, voxels of 0.1 m.
  EXPECT_TRUE(room.min.isApprox(Eigen::Vector3d(-0.7, -3.2, 0.3), 1e-12)) << room.min.transpose();
  EXPECT_TRUE(room.max.isApprox(Eigen::Vector3d(9.7, 3.2, 2.2), 1e-12)) << room.max.transpose();
}

TEST(TrackingPlannerOptions, TheBandIsTheSquareInscribedInTheFootprint) {
  const scenario::Scenario scenario = scenario::parseScenario(test::paperObstaclesText(), "test.yaml");
  const planning::TrackingPlannerOptions options = trackingPlannerOptions(scenario);
  const double radius =
      tagFootprintRadius(scenario.tracking.offset.z(), options.visibility.tan_half_fov, scenario.target.tag.size);
  EXPECT_GT(radius, 0.0);
  EXPECT_NEAR(options.visibility.half_width_m * std::sqrt(2.0), radius, 1e-12);
}

// paper_obstacles' wall spans x 4.0-4.3 and y -2.0-2.0 (with the hole under a lintel at
// |y| < 0.5); its room reaches x -1 to 10, y -3.5 to 3.5.
TEST(MostOpenYaw, TurnsAForwardViewAwayFromANearWall) {
  const scenario::Scenario scenario = scenario::parseScenario(test::paperObstaclesText(), "test.yaml");
  const map::VoxelGrid grid = buildPlanningMap(scenario);
  // 0.3 m before the wall at the lintel's height, facing it: the view back into the room
  // (-x) runs the full 4 m; +x ends at the wall after 0.3 m.
  const double yaw = mostOpenYaw(grid, Eigen::Vector3d(3.7, 0.0, 1.5), 0.0, 4.0);
  EXPECT_GT(std::abs(yaw), M_PI / 2) << yaw;
  // Of the headings open for 4 m, the nearest to the current one: facing +y (left along the
  // wall, open up to the room's wall 3.5 m away and less), the turn is towards -x, not past it.
  const double from_left = mostOpenYaw(grid, Eigen::Vector3d(3.7, 0.0, 1.5), M_PI / 2, 4.0);
  EXPECT_GT(from_left, M_PI / 2) << from_left;
  EXPECT_LT(from_left, M_PI) << from_left;
}

TEST(MostOpenYaw, TakesTheHeadingNearestTheCurrentOneWhenEveryWayIsAsOpen) {
  const scenario::Scenario scenario = scenario::parseScenario(test::paperObstaclesText(), "test.yaml");
  const map::VoxelGrid grid = buildPlanningMap(scenario);
  // In the middle of the room's free half (x 0-2), 1 m of range is open in every direction.
  EXPECT_NEAR(mostOpenYaw(grid, Eigen::Vector3d(1.0, 0.0, 1.0), 0.7, 1.0), 2.0 * M_PI * 4 / 36, 1e-12);
}

}  // namespace
}  // namespace quadtrack::system
