#include <gtest/gtest.h>

#include <cmath>

#include "worldgen/floor_map.hpp"

namespace quadtrack::worldgen {
namespace {

common::AxisBox box(double x0, double y0, double z0, double x1, double y1, double z1) {
  return {Eigen::Vector3d(x0, y0, z0), Eigen::Vector3d(x1, y1, z1)};
}

// A 10 × 6 m room with a 2 m tall block in its middle and a lintel (from 0.4 m up) that the
// UGV drives under.
FloorMap roomWithBlock(double tall_extra = 0.0) {
  return FloorMap(box(0, 0, 0, 10, 6, 3), {box(4, 1, 0, 6, 5, 2), box(1, 1, 0.4, 2, 2, 3)}, 0.3, 1.0, tall_extra, 0.1);
}

TEST(FloorMap, ClearanceIsTheDistanceToTheNearestFootprintOrWall) {
  const FloorMap floor = roomWithBlock();
  ASSERT_EQ(floor.footprints().size(), 1U);  // the lintel does not block the floor
  EXPECT_DOUBLE_EQ(floor.clearance({3.0, 3.0}), 1.0);               // 1 m left of the block
  EXPECT_DOUBLE_EQ(floor.clearance({7.0, 5.5}), 0.5);               // the wall at y = 6
  EXPECT_NEAR(floor.clearance({6.5, 5.25}), std::hypot(0.5, 0.25), 1e-12);  // the block's corner (6, 5)
  EXPECT_LE(floor.clearance({5.0, 3.0}), 0.0);                      // inside the block
  EXPECT_DOUBLE_EQ(floor.clearance({1.5, 1.5}), 1.5);               // under the lintel, 1.5 m from x = 0
}

TEST(FloorMap, TallObstaclesAndWallsNeedTheExtraMargin) {
  const FloorMap floor = roomWithBlock(0.1);
  EXPECT_DOUBLE_EQ(floor.clearance({3.0, 3.0}), 0.9);
  EXPECT_DOUBLE_EQ(floor.clearance({7.0, 5.5}), 0.4);
  // A block lower than tall_height keeps its plain distance.
  const FloorMap low(box(0, 0, 0, 10, 6, 3), {box(4, 1, 0, 6, 5, 0.8)}, 0.3, 1.0, 0.1, 0.1);
  EXPECT_DOUBLE_EQ(low.clearance({3.0, 3.0}), 1.0);
}

TEST(FloorMap, RouteGoesAroundTheBlockKeepingItsClearance) {
  const FloorMap floor = roomWithBlock();
  const Eigen::Vector2d from(2.0, 3.0);
  const Eigen::Vector2d to(8.0, 3.0);
  const auto route = floor.route(from, to, 0.4);
  ASSERT_TRUE(route.has_value());
  ASSERT_GE(route->size(), 3U);  // it must turn to pass the block
  EXPECT_EQ(route->front(), from);
  EXPECT_EQ(route->back(), to);
  double length = 0.0;
  for (std::size_t i = 1; i < route->size(); ++i) {
    EXPECT_TRUE(floor.segmentClear((*route)[i - 1], (*route)[i], 0.4)) << i;
    length += ((*route)[i] - (*route)[i - 1]).norm();
  }
  // The shortest way keeps 0.4 m around the block's corners (4, 5) and (6, 5) (or (4, 1)
  // and (6, 1)): tangents of length √(|c − p|² − r²) from the ends, the 2 m side and two
  // arcs of radius 0.4 over the turn of the tangents, 45° + asin(r / |c − p|). A route on a
  // 0.1 m grid cut straight is longer by less than a cell per corner.
  const double r = 0.4;
  const double d = std::hypot(2.0, 2.0);
  const double shortest = 2.0 * std::sqrt(d * d - r * r) + 2.0 + 2.0 * r * (M_PI / 4.0 + std::asin(r / d));
  EXPECT_GE(length, shortest - 1e-9);
  EXPECT_LE(length, shortest + 0.3);
}

TEST(FloorMap, NoRouteThroughAGapNarrowerThanTheClearance) {
  // A wall across the room with a 0.6 m gap: 0.25 m of clearance passes (the cells' centres
  // lie 0.025 m off the gap's middle), 0.35 m does not.
  const FloorMap floor(box(0, 0, 0, 10, 6, 3), {box(5, 0, 0, 5.2, 2.7, 3), box(5, 3.3, 0, 5.2, 6, 3)}, 0.3, 1.0, 0.0,
                       0.05);
  EXPECT_TRUE(floor.route({2.0, 3.0}, {8.0, 3.0}, 0.25).has_value());
  EXPECT_FALSE(floor.route({2.0, 3.0}, {8.0, 3.0}, 0.35).has_value());
  EXPECT_FALSE(floor.route({5.1, 1.0}, {8.0, 3.0}, 0.1).has_value());  // starts in the wall
}

}  // namespace
}  // namespace quadtrack::worldgen
