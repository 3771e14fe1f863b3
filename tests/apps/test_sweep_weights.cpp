#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "system/planning_map.hpp"
#include "apps/sweep_weights_command.hpp"
#include "common/input_error.hpp"
#include "planning/trajectory_metrics.hpp"

namespace quadtrack::apps {
namespace {

// Margin for "strictly smaller": far above the QP's numerical noise (relative tolerance
// 1e-10 on a cost of order 1 moves lengths by ~1e-8 m), far below the measured effects.
constexpr double kStrict = 1e-6;
// The hull bounds are met to the QP's primal tolerance; 1e-6 leaves room for rounding.
constexpr double kLimitTolerance = 1e-6;

// Independent of the corridor: the UAV sphere clears every obstacle and the room's walls,
// and the velocity and acceleration limits hold at dense samples.
void expectSafeAndFeasible(const planning::BezierTrajectory& trajectory, const scenario::Scenario& s,
                           const std::string& label) {
  ASSERT_FALSE(trajectory.empty()) << label;
  const common::AxisBox& room = s.world.bounds;
  for (double t = trajectory.startTime(); t <= trajectory.endTime(); t += 0.005) {
    const Eigen::Vector3d p = trajectory.evaluate(t);
    for (const common::AxisBox& obstacle : s.world.obstacles) {
      ASSERT_GE(obstacle.distanceTo(p), s.uav.radius - 1e-9) << label << " hits an obstacle at t = " << t;
    }
    const double wall_clearance = std::min((p - room.min).minCoeff(), (room.max - p).minCoeff());
    ASSERT_GE(wall_clearance, s.uav.radius - 1e-9) << label << " leaves the room at t = " << t;
    ASSERT_LE(trajectory.evaluate(t, 1).cwiseAbs().maxCoeff(), s.uav.max_velocity + kLimitTolerance) << label;
    ASSERT_LE(trajectory.evaluate(t, 2).cwiseAbs().maxCoeff(), s.uav.max_acceleration + kLimitTolerance) << label;
  }
}

// Fig. 4: (a) → (b) → (c) raise λ2 and shorten the trajectory; (a) → (d) → (e) → (f) raise
// λ1 and bring it closer to the target.
void expectPaperTrends(const std::vector<SweepCase>& cases, const scenario::Scenario& s) {
  ASSERT_EQ(cases.size(), 6u);
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const std::string label = std::string("case ") + static_cast<char>('a' + k);
    ASSERT_TRUE(cases[k].plan.ok()) << label << ": " << cases[k].plan.message;
    expectSafeAndFeasible(cases[k].plan.trajectory, s, label);
  }
  EXPECT_LT(cases[1].length, cases[0].length - kStrict);
  EXPECT_LT(cases[2].length, cases[1].length - kStrict);
  EXPECT_LT(cases[3].mean_distance, cases[0].mean_distance - kStrict);
  EXPECT_LT(cases[4].mean_distance, cases[3].mean_distance - kStrict);
  EXPECT_LT(cases[5].mean_distance, cases[4].mean_distance - kStrict);
}

TEST(SweepWeights, PaperPairsInOrder) {
  const std::vector<WeightPair> pairs = paperWeightPairs();
  ASSERT_EQ(pairs.size(), 6u);
  EXPECT_EQ(pairs[0].lambda1, 0.0);
  EXPECT_EQ(pairs[0].lambda2, 0.0);
  EXPECT_EQ(pairs[3].lambda1, 1e-3);
  EXPECT_EQ(pairs[3].lambda2, 1e-4);
  EXPECT_EQ(pairs[5].lambda1, 1.0);
  EXPECT_EQ(pairs[5].lambda2, 2.0);
}

TEST(SweepWeights, PaperTrendsFromTheStart) {
  const scenario::Scenario s = scenario::loadBuiltinScenario("paper_obstacles");
  expectPaperTrends(sweepWeights(s, SweepSettings{}, paperWeightPairs()), s);
}

// Behind the wall, as in Fig. 4: the corridor goes around its end and the target is on
// the other side, so the weights reshape a long trajectory through several cubes.
TEST(SweepWeights, PaperTrendsAroundTheWall) {
  const scenario::Scenario s = scenario::loadBuiltinScenario("paper_obstacles");
  SweepSettings settings;
  settings.time = 18.0;
  settings.from = Eigen::Vector3d(3.0, 0.0, 1.0);
  const std::vector<SweepCase> cases = sweepWeights(s, settings, paperWeightPairs());
  expectPaperTrends(cases, s);
  ASSERT_EQ(cases.size(), 6u);
  EXPECT_GE(cases[0].plan.corridor.boxes.size(), 3u);
  // The detour: much longer than the straight line to the goal.
  const Eigen::Vector3d goal = cases[0].plan.trajectory.evaluate(cases[0].plan.trajectory.endTime());
  EXPECT_GT(cases[0].length, 1.5 * (goal - *settings.from).norm());
}

TEST(SweepWeights, RejectsBadSettings) {
  const scenario::Scenario s = scenario::loadBuiltinScenario("paper_obstacles");
  SweepSettings outside;
  outside.from = Eigen::Vector3d(99.0, 0.0, 1.0);
  EXPECT_THROW(sweepWeights(s, outside, paperWeightPairs()), common::InputError);
  SweepSettings negative;
  negative.time = -1.0;
  EXPECT_THROW(sweepWeights(s, negative, paperWeightPairs()), common::InputError);
  SweepSettings degree;
  degree.degree = 4;
  EXPECT_THROW(sweepWeights(s, degree, paperWeightPairs()), common::InputError);
}

}  // namespace
}  // namespace quadtrack::apps
