#include <gtest/gtest.h>

#include "map/voxel_grid.hpp"
#include "scenario/scenario_writer.hpp"
#include "sim/ugv.hpp"
#include "worldgen/world_generator.hpp"

namespace quadtrack::worldgen {
namespace {

GeneratedWorld generated(WorldKind kind, std::uint64_t seed) {
  GeneratorOptions options;
  options.kind = kind;
  options.seed = seed;
  std::string error;
  std::optional<GeneratedWorld> world = generateWorld(options, &error);
  EXPECT_TRUE(world.has_value()) << error;
  return world.value_or(GeneratedWorld{});
}

// Distance in the floor plane from p to the box's footprint.
double footprintDistance(const common::AxisBox& box, const Eigen::Vector2d& p) {
  return (box.min.head<2>() - p).cwiseMax(p - box.max.head<2>()).cwiseMax(0.0).norm();
}

TEST(WorldGenerator, SameInputsGiveTheSameWorldAndSeedsDiffer) {
  for (WorldKind kind : allWorldKinds()) {
    const std::string a = scenario::formatScenarioYaml(generated(kind, 7).scenario);
    EXPECT_EQ(a, scenario::formatScenarioYaml(generated(kind, 7).scenario)) << toString(kind);
    EXPECT_NE(a, scenario::formatScenarioYaml(generated(kind, 8).scenario)) << toString(kind);
  }
  EXPECT_NE(scenario::formatScenarioYaml(generated(WorldKind::kForest, 7).scenario),
            scenario::formatScenarioYaml(generated(WorldKind::kRoom, 7).scenario));
}

// Every world: a valid scenario file, a route the UGV drives with its body clear of what it
// cannot pass under and inside the room, within the drawn speed and height ranges, its
// corners within the lateral acceleration, and a UAV start free in the planning map.
TEST(WorldGenerator, EveryKindGivesAValidDrivableWorld) {
  constexpr double kBodyHalfDiagonal = 0.285;  // the 0.45 × 0.35 m body
  for (WorldKind kind : allWorldKinds()) {
    for (std::uint64_t seed = 1; seed <= 6; ++seed) {
      SCOPED_TRACE(std::string(toString(kind)) + " seed " + std::to_string(seed));
      const GeneratedWorld world = generated(kind, seed);
      const scenario::Scenario s =
          scenario::parseScenario(scenario::formatScenarioYaml(world.scenario), "generated.yaml");
      EXPECT_GE(s.target.speed, 0.2);
      EXPECT_LE(s.target.speed, 2.0);
      EXPECT_GE(s.tracking.offset.z(), 0.8);
      EXPECT_LE(s.tracking.offset.z(), 2.0);
      ASSERT_TRUE(s.target.max_turn_rate.has_value());
      EXPECT_LE(s.target.speed * *s.target.max_turn_rate, 2.0 + 0.01 * s.target.speed);  // rounding to 0.01
      sim::UgvOptions ugv;
      ugv.speed_m_s = s.target.speed;
      ugv.max_turn_rate_rad_s = *s.target.max_turn_rate;
      ugv.max_acceleration_m_s2 = *s.target.max_acceleration;
      std::string error;
      const std::optional<sim::UgvPath> path = sim::UgvPath::create(s.target.waypoints, ugv, &error);
      ASSERT_TRUE(path.has_value()) << error;
      EXPECT_LE(path->duration_s() + 2.0, s.duration);
      EXPECT_LE(s.duration, GeneratorOptions{}.max_duration + 1.0);
      for (double t = 0.0; t <= path->duration_s(); t += 0.01) {
        const Eigen::Vector2d p = path->sample(t).p_world_xy;
        ASSERT_TRUE(s.world.bounds.contains(Eigen::Vector3d(p.x(), p.y(), s.world.bounds.center().z()), -kBodyHalfDiagonal)) << t;
        for (const common::AxisBox& obstacle : s.world.obstacles) {
          if (obstacle.min.z() >= 0.3) continue;  // the UGV drives under it
          ASSERT_GT(footprintDistance(obstacle, p), kBodyHalfDiagonal) << t;
        }
      }
      map::VoxelGrid grid(s.world.bounds, s.world.resolution);
      for (const common::AxisBox& obstacle : s.world.obstacles) grid.addBox(obstacle);
      grid.inflate(s.uav.radius);
      const std::optional<map::VoxelIndex> start = grid.indexOf(s.uav.start_position);
      ASSERT_TRUE(start.has_value());
      EXPECT_TRUE(grid.isFree(*start));
    }
  }
}

TEST(WorldGenerator, WallsRoutesCrossEveryWallAndHolesAreTheUgvs) {
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    const scenario::Scenario s = generated(WorldKind::kWalls, seed).scenario;
    ASSERT_FALSE(s.world.obstacles.empty());
    const double start_x = s.target.waypoints.front().x();
    const double end_x = s.target.waypoints.back().x();
    for (const common::AxisBox& wall : s.world.obstacles) {
      EXPECT_LT(start_x, wall.min.x()) << seed;
      EXPECT_GT(end_x, wall.max.x()) << seed;
      if (wall.min.z() == 0.0) continue;
      // A lintel: the UGV (0.2 m tall) drives under it, the UAV (a 0.4 m sphere) cannot
      // pass, with room to spare for the planning map's 0.1 m voxels.
      EXPECT_GE(wall.min.z(), 0.35) << seed;
      EXPECT_LE(wall.min.z(), 0.45) << seed;
    }
  }
}

TEST(WorldGenerator, RangesAreHonouredAndBadOptionsNamed) {
  GeneratorOptions options;
  options.kind = WorldKind::kAisles;
  options.min_speed = options.max_speed = 0.5;
  options.min_height = options.max_height = 1.5;
  std::string error;
  const std::optional<GeneratedWorld> world = generateWorld(options, &error);
  ASSERT_TRUE(world.has_value()) << error;
  EXPECT_EQ(world->scenario.target.speed, 0.5);
  EXPECT_EQ(world->scenario.tracking.offset.z(), 1.5);
  EXPECT_GE(world->scenario.world.bounds.max.z(), 0.2 + 1.5 + 0.2 + 0.3 - 1e-9);  // room above the UAV
  options.min_speed = 1.0;
  EXPECT_FALSE(generateWorld(options, &error).has_value());
  EXPECT_NE(error.find("speed range"), std::string::npos) << error;
  options = GeneratorOptions{};
  options.max_height = 3.0;
  EXPECT_FALSE(generateWorld(options, &error).has_value());
  EXPECT_NE(error.find("height range"), std::string::npos) << error;
}

}  // namespace
}  // namespace quadtrack::worldgen
