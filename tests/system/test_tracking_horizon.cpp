#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "common/input_error.hpp"
#include "scenario/scenario.hpp"
#include "system/loop_options.hpp"
#include "system/planning_map.hpp"
#include "system/tracking_horizon.hpp"

namespace quadtrack::system {
namespace {

HorizonInputs straight(double speed, double height = 0.8) {
  HorizonInputs in;
  in.max_s = 3.0;
  in.target_speed_m_s = speed;
  in.target_turn_rate_rad_s = 0.0;
  in.tracking_height_m = height;
  in.narrow_half_fov_rad = std::atan(0.75);  // 240 px of a 320 px focal length: 0.6 m across at 0.8 m
  return in;
}

// A small scenario whose last section is `planner: ` followed by planner_section.
std::string scenarioWithPlanner(const std::string& planner_section) {
  return R"(version: 1
name: h
duration: 5
seed: 1
world: {bounds: {min: [0, 0, 0], max: [5, 5, 3]}, resolution: 0.1, obstacles: []}
uav: {start: {position: [1, 1, 1], yaw: 0}, radius: 0.2, limits: {velocity: 2, acceleration: 3}}
target: {tag: {family: tag36h11, id: 0, size: 0.2}, height: 0.2, path: {speed: 0.5, waypoints: [[1, 1], [4, 4]]}}
tracking: {offset: [0, 0, 0.8], weights: {tracking: 0.1, length: 0.01}}
)" "planner: " + planner_section + "\n";
}

TEST(TrackingHorizon, APaperSpeedTargetKeepsTheLongestHorizon) {
  // 0.17 m/s covers 0.6 m of footprint in 3.5 s: more than the 3 s.
  EXPECT_DOUBLE_EQ(trustedHorizon(straight(0.17), HorizonOptions{}), 3.0);
  EXPECT_DOUBLE_EQ(trustedHorizon(straight(0.0), HorizonOptions{}), 3.0);
}

TEST(TrackingHorizon, ShrinksWithSpeedAsTheFootprintAllows) {
  // 0.6 m of half-width at 0.4 m/s: 1.5 s; twice the height, twice the time.
  EXPECT_NEAR(trustedHorizon(straight(0.4), HorizonOptions{}), 1.5, 1e-12);
  EXPECT_NEAR(trustedHorizon(straight(0.4, 1.2), HorizonOptions{}), 2.25, 1e-12);
  HorizonOptions half;
  half.view_fraction = 0.5;
  EXPECT_NEAR(trustedHorizon(straight(0.2), half), 1.5, 1e-12);
  // Faster than the minimum allows: the minimum.
  EXPECT_DOUBLE_EQ(trustedHorizon(straight(1.5), HorizonOptions{}), 1.0);
}

TEST(TrackingHorizon, ATurnInProgressIsFollowedOnlyPartWayRound) {
  HorizonInputs turning = straight(0.1);
  turning.target_turn_rate_rad_s = -0.25;  // either direction: 0.5 rad of it takes 2 s
  EXPECT_NEAR(trustedHorizon(turning, HorizonOptions{}), 2.0, 1e-12);
  turning.target_turn_rate_rad_s = 2.0;
  EXPECT_DOUBLE_EQ(trustedHorizon(turning, HorizonOptions{}), 1.0);
}

TEST(TrackingHorizon, TheMinimumEqualToTheLongestIsThePapersFixedHorizon) {
  HorizonOptions fixed;
  fixed.min_s = 3.0;
  HorizonInputs fast = straight(2.0);
  fast.target_turn_rate_rad_s = 1.0;
  EXPECT_DOUBLE_EQ(trustedHorizon(fast, fixed), 3.0);
  // A minimum above a scenario's shorter longest horizon gives the longest.
  fast.max_s = 0.8;
  EXPECT_DOUBLE_EQ(trustedHorizon(fast, HorizonOptions{}), 0.8);
  HorizonInputs broken = straight(std::numeric_limits<double>::quiet_NaN());
  EXPECT_DOUBLE_EQ(trustedHorizon(broken, HorizonOptions{}), 3.0);
}

TEST(TrackingHorizon, ALostTargetIsPlannedOverAtMostTheLostHorizon) {
  HorizonInputs lost = straight(0.17);  // tracked, this would keep the longest 3 s
  lost.target_lost = true;
  EXPECT_DOUBLE_EQ(trustedHorizon(lost, HorizonOptions{}), 1.5);
  HorizonInputs fast = straight(0.5);  // 0.6 m of half-width at 0.5 m/s: 1.2 s
  fast.target_lost = true;
  EXPECT_NEAR(trustedHorizon(fast, HorizonOptions{}), 1.2, 1e-12);  // a loss trusts it no farther
  HorizonOptions fixed;  // the paper's fixed horizon stays fixed
  fixed.min_s = 3.0;
  EXPECT_DOUBLE_EQ(trustedHorizon(lost, fixed), 3.0);
  HorizonOptions short_lost;
  short_lost.lost_max_s = 0.5;  // below the minimum: the minimum
  EXPECT_DOUBLE_EQ(trustedHorizon(lost, short_lost), 1.0);
  HorizonInputs broken = lost;  // an estimate gone bad is trusted no farther either
  broken.target_speed_m_s = std::numeric_limits<double>::quiet_NaN();
  EXPECT_DOUBLE_EQ(trustedHorizon(broken, HorizonOptions{}), 1.5);
  lost.max_s = 1.2;  // above the longest: the longest
  EXPECT_DOUBLE_EQ(trustedHorizon(lost, HorizonOptions{}), 1.2);
}

TEST(TrackingHorizon, ScenarioKeysSetTheOptionsAndBadOnesAreNamed) {
  std::string text =
      scenarioWithPlanner("{horizon: 2.5, min_horizon: 0.7, max_heading_change: 0.3, view_fraction: 0.8, lost_horizon: 1.2}");
  const HorizonOptions options = horizonOptions(scenario::parseScenario(text, "h.yaml"));
  EXPECT_EQ(options.min_s, 0.7);
  EXPECT_EQ(options.max_heading_change_rad, 0.3);
  EXPECT_EQ(options.view_fraction, 0.8);
  EXPECT_EQ(options.lost_max_s, 1.2);
  // summary.json's planner block, pasted back as the section, gives the same options.
  const nlohmann::json block = plannerOptionsJson(scenario::parseScenario(text, "h.yaml"));
  EXPECT_EQ(block["horizon"], 2.5);
  std::string pasted = text.substr(0, text.find("planner:"));
  pasted += "planner: " + block.dump() + "\n";
  const HorizonOptions again = horizonOptions(scenario::parseScenario(pasted, "pasted.yaml"));
  EXPECT_EQ(again.min_s, options.min_s);
  EXPECT_EQ(again.max_heading_change_rad, options.max_heading_change_rad);
  EXPECT_EQ(again.view_fraction, options.view_fraction);
  EXPECT_EQ(again.lost_max_s, options.lost_max_s);
  const std::string lost_zero = std::string(text).replace(text.find("lost_horizon: 1.2"), 17, "lost_horizon: 0");
  try {
    scenario::parseScenario(lost_zero, "h.yaml");
    ADD_FAILURE() << "a lost horizon of 0 was accepted";
  } catch (const common::InputError& error) {
    EXPECT_NE(std::string(error.what()).find("planner.lost_horizon"), std::string::npos) << error.what();
  }
  text.replace(text.find("min_horizon: 0.7"), 16, "min_horizon: 2.6");
  try {
    scenario::parseScenario(text, "h.yaml");
    ADD_FAILURE() << "a minimum above the horizon was accepted";
  } catch (const common::InputError& error) {
    EXPECT_NE(std::string(error.what()).find("planner.min_horizon"), std::string::npos) << error.what();
  }
}

TEST(TrackingHorizon, ThePlannerBlockOfAShortHorizonPastesBack) {
  // planner.horizon below the default minimum (1 s): the block says the minimum in effect,
  // the horizon, which reads back, where the default itself would be refused.
  const std::string text = scenarioWithPlanner("{horizon: 0.8}");
  const nlohmann::json block = plannerOptionsJson(scenario::parseScenario(text, "h.yaml"));
  EXPECT_EQ(block["min_horizon"], 0.8);
  const std::string pasted = text.substr(0, text.find("planner:")) + "planner: " + block.dump() + "\n";
  const scenario::Scenario again = scenario::parseScenario(pasted, "pasted.yaml");
  EXPECT_EQ(again.planner.horizon, 0.8);
}

}  // namespace
}  // namespace quadtrack::system
