#include <gtest/gtest.h>

#include <cmath>

#include "system/planning_map.hpp"
#include "system/target_path.hpp"
#include "planning/tracking_planner.hpp"
#include "planning/visible_goal.hpp"
#include "scenario/scenario.hpp"

namespace quadtrack::planning {
namespace {

using common::AxisBox;

map::VoxelGrid scenarioGrid(const scenario::Scenario& s) { return system::buildPlanningMap(s); }

TrackingPlannerOptions optionsFor(const scenario::Scenario& s) { return system::trackingPlannerOptions(s); }

// The scenario's options without the stretch memory: every replan starts at level 0.
TrackingPlannerOptions forgetfulOptionsFor(const scenario::Scenario& s) {
  TrackingPlannerOptions options = optionsFor(s);
  options.stretch_memory_s = 0.0;
  return options;
}

// The start of the returned trajectory is the state it was planned from (continuity of
// the commands), and it ends at the corridor's goal.
void expectStartsAtTheState(const PlanResult& result, const PlannerState& state) {
  ASSERT_FALSE(result.trajectory.empty());
  EXPECT_DOUBLE_EQ(result.trajectory.startTime(), state.time);
  EXPECT_LT((result.trajectory.evaluate(state.time) - state.position).norm(), 1e-7);
  EXPECT_LT((result.trajectory.evaluate(state.time, 1) - state.velocity).norm(), 1e-7);
  EXPECT_LT((result.trajectory.evaluate(state.time, 2) - state.acceleration).norm(), 1e-6);
}

TEST(TrackingPlanner, PlansOnBothPaperScenarios) {
  for (const char* name : {"paper_open_room", "paper_obstacles"}) {
    const scenario::Scenario s = scenario::loadBuiltinScenario(name);
    const map::VoxelGrid grid = scenarioGrid(s);
    TrackingPlanner planner(optionsFor(s));
    const SampledPath target = system::scenarioTargetPath(s);
    for (double time : {0.0, 10.0, 30.0}) {  // free start points in both worlds
      PlannerState state;
      state.time = time;
      state.position = target.at(time) + s.tracking.offset + Eigen::Vector3d(-0.8, 0.3, -0.2);
      state.velocity = Eigen::Vector3d(0.3, -0.1, 0.05);
      state.acceleration = Eigen::Vector3d(0.2, 0.0, -0.1);
      const PlanResult result = planner.plan(state, target, grid);
      ASSERT_TRUE(result.ok()) << name << " t " << time << ": " << result.message;
      expectStartsAtTheState(result, state);
      EXPECT_LT((result.trajectory.evaluate(result.trajectory.endTime()) - result.path.goal_world).norm(), 1e-6);
      ASSERT_EQ(result.segment_cubes.size(), result.trajectory.segments().size());
      // Every control point, so the whole curve, keeps the control margin inside its cube
      // (the start and the goal lie farther inside here).
      const double margin = planner.options().control_margin_m;
      for (std::size_t j = 0; j < result.segment_cubes.size(); ++j) {
        const AxisBox& cube = result.corridor.boxes[static_cast<std::size_t>(result.segment_cubes[j])].box;
        const AxisBox inner{cube.min.array() + margin, cube.max.array() - margin};
        const auto& points = result.trajectory.segments()[j].control_points;
        for (Eigen::Index i = 0; i < points.cols(); ++i) {
          EXPECT_TRUE(inner.contains(Eigen::Vector3d(points.col(i)), 1e-6)) << name << " t " << time << " segment " << j;
        }
      }
      EXPECT_GT(result.cost.snap, 0.0);
      EXPECT_GT(result.cost.length, 0.0);
      EXPECT_GT(result.timing_ms.total, 0.0);
    }
  }
}

// A free end relaxes eq. (15): on the same corridor and times the optimum can only be
// cheaper, and the end is no longer pinned to the goal.
TEST(TrackingPlanner, FreeEndIsARelaxationOfTheTargetState) {
  const scenario::Scenario s = scenario::loadBuiltinScenario("paper_obstacles");
  const map::VoxelGrid grid = scenarioGrid(s);
  const SampledPath target = system::scenarioTargetPath(s);
  TrackingPlannerOptions fixed_options = optionsFor(s);
  fixed_options.qp.weight_tracking = 1.0;
  TrackingPlannerOptions free_options = fixed_options;
  free_options.end_condition = EndCondition::kFree;
  PlannerState state;
  state.time = 5.0;
  state.position = target.at(state.time) + s.tracking.offset + Eigen::Vector3d(-0.8, 0.3, -0.2);
  const PlanResult fixed = TrackingPlanner(fixed_options).plan(state, target, grid);
  const PlanResult free = TrackingPlanner(free_options).plan(state, target, grid);
  ASSERT_TRUE(fixed.ok()) << fixed.message;
  ASSERT_TRUE(free.ok()) << free.message;
  ASSERT_EQ(fixed.time_stretches, free.time_stretches);
  expectStartsAtTheState(free, state);
  auto weighted = [&](const PlanCost& c) {
    return c.snap + fixed_options.qp.weight_tracking * c.tracking + fixed_options.qp.weight_length * c.length;
  };
  EXPECT_LE(weighted(free.cost), weighted(fixed.cost) * (1.0 + 1e-9));
  const Eigen::Vector3d free_end = free.trajectory.evaluate(free.trajectory.endTime());
  EXPECT_GT((free_end - fixed.path.goal_world).norm(), 1e-3);

  free_options.qp.weight_tracking = 0.0;  // nothing would pull the free end to the target
  std::string error;
  EXPECT_FALSE(free_options.isValid(&error));
  EXPECT_NE(error.find("end_condition"), std::string::npos);
}

// A target driving away at 2 m/s from a UAV at rest in the open room: with a 1 s horizon
// the goal 2 m off is out of reach (3 m/s, 4 m/s²: the trapezoid needs ≥ 1.2 s), so the
// trajectory ends later, where the target is at its end, with the target's velocity; a
// static target within reach keeps the horizon.
TEST(TrackingPlanner, EndsWhereTheTargetIsWhenTheHorizonIsTooShort) {
  scenario::Scenario s = scenario::loadBuiltinScenario("paper_open_room");
  s.uav.max_velocity = 3.0;
  s.uav.max_acceleration = 4.0;
  const map::VoxelGrid grid = scenarioGrid(s);
  TrackingPlannerOptions options = optionsFor(s);
  options.horizon = 1.0;
  TrackingPlanner planner(options);
  PlannerState state;
  state.position = Eigen::Vector3d(0.5, 0.0, 1.0);
  SampledPath moving;
  for (int k = 0; k <= 100; ++k) {
    moving.times.push_back(0.05 * k);
    moving.positions.emplace_back(0.5 + 2.0 * 0.05 * k, 0.0, 0.2);
  }
  const PlanResult chase = planner.plan(state, moving, grid);
  ASSERT_TRUE(chase.ok()) << chase.message;
  const double end_time = chase.trajectory.endTime();
  EXPECT_GT(end_time, 1.2);
  // The goal is the target (plus offset) at the end time, snapped to its voxel centre.
  const Eigen::Vector3d target_at_end = moving.at(end_time) + options.offset;
  EXPECT_LT((chase.trajectory.evaluate(end_time) - target_at_end).norm(), 0.5 * std::sqrt(3.0) * grid.resolution() + 1e-9);
  if (chase.time_stretches < 2) {  // eq. (15) end velocity, until the stretches free it
    EXPECT_LT((chase.trajectory.evaluate(end_time, 1) - Eigen::Vector3d(2.0, 0.0, 0.0)).norm(), 1e-6);
  }
  SampledPath parked;
  parked.times = {0.0, 5.0};
  parked.positions = {Eigen::Vector3d(1.0, 0.3, 0.2), Eigen::Vector3d(1.0, 0.3, 0.2)};
  const PlanResult stay = planner.plan(state, parked, grid);
  ASSERT_TRUE(stay.ok()) << stay.message;
  EXPECT_NEAR(stay.trajectory.endTime(), 1.0, 1e-9);
}

TEST(TrackingPlanner, FallsBackToRestWhenTheTargetCannotBeReached) {
  // The target beyond a wall across the whole room.
  map::VoxelGrid grid(AxisBox{Eigen::Vector3d::Zero(), Eigen::Vector3d(4, 2, 2)}, 0.1);
  grid.addBox(AxisBox{Eigen::Vector3d(1.9, 0, 0), Eigen::Vector3d(2.1, 2, 2)});
  grid.inflate(0.2);
  const SampledPath target{{0.0, 10.0}, {{3.5, 1.0, 0.2}, {3.5, 1.2, 0.2}}};
  TrackingPlanner planner;
  PlannerState state;
  state.position = Eigen::Vector3d(0.8, 1.0, 1.0);
  state.velocity = Eigen::Vector3d(0.5, 0.0, 0.0);
  const PlanResult result = planner.plan(state, target, grid);
  EXPECT_EQ(result.status, PlanStatus::kFallback) << result.message;
  EXPECT_NE(result.message.find("unreachable"), std::string::npos) << result.message;
  expectStartsAtTheState(result, state);
  EXPECT_LT(result.trajectory.evaluate(result.trajectory.endTime(), 1).norm(), 1e-7);  // at rest
  EXPECT_LT(result.trajectory.evaluate(result.trajectory.endTime(), 2).norm(), 1e-6);
  const AxisBox& cube = result.corridor.boxes.front().box;
  for (double t = 0.0; t <= result.trajectory.endTime(); t += 0.01) {
    EXPECT_TRUE(cube.contains(result.trajectory.evaluate(t), 1e-6));
  }
}

// Around a pillar's corner the optimum cuts as close as its cubes let it: with the control
// margin the whole curve keeps the radius plus the margin from the pillar; without it, it
// comes to the radius itself.
TEST(TrackingPlanner, KeepsTheControlMarginFromObstacles) {
  const AxisBox pillar{Eigen::Vector3d(1.8, 1.0, 0.0), Eigen::Vector3d(2.2, 3.0, 2.0)};
  const double radius = 0.2;
  map::VoxelGrid grid(AxisBox{Eigen::Vector3d::Zero(), Eigen::Vector3d(4, 4, 2)}, 0.1);
  grid.addBox(pillar);
  grid.inflate(radius);
  // The target's line from (0.5, 2.5) to (3.5, 2.5) runs through the pillar (its goal at 3 s
  // inside it moves east of it): the UAV goes round the pillar's north end at y = 3 and
  // cuts the corners there.
  SampledPath target;
  for (double t = 0.0; t <= 20.0 + 1e-9; t += 0.1) {
    target.times.push_back(t);
    target.positions.emplace_back(std::min(0.5 + 0.5 * t, 3.5), 2.5, 0.2);
  }
  PlannerState state;
  state.position = Eigen::Vector3d(0.5, 2.5, 1.0);
  const auto closest = [&](double margin_m) {
    TrackingPlannerOptions options;
    options.control_margin_m = margin_m;
    TrackingPlanner planner(options);
    const PlanResult result = planner.plan(state, target, grid, 3.0);
    EXPECT_TRUE(result.ok()) << result.message;
    double distance = INFINITY;
    for (double t = result.trajectory.startTime(); t <= result.trajectory.endTime(); t += 0.002) {
      distance = std::min(distance, pillar.distanceTo(result.trajectory.evaluate(t)));
    }
    return distance;
  };
  const double margin = TrackingPlannerOptions{}.control_margin_m;
  EXPECT_GE(closest(margin), radius + margin - 1e-6);
  EXPECT_LT(closest(0.0), radius + 0.5 * margin);
}

// A start within the margin of the room's wall, moving towards it: the first cube's face
// stays where it was, so the plan has room to turn away (a face clamped to the start would
// leave none, infeasible at any duration, and the fallback's cube the same).
TEST(TrackingPlanner, AStartNearAFaceKeepsTheMarginsRoom) {
  map::VoxelGrid grid(AxisBox{Eigen::Vector3d::Zero(), Eigen::Vector3d(4, 4, 2)}, 0.1);
  grid.inflate(0.2);  // free from 0.2 m off each wall
  TrackingPlanner planner;
  const double margin = planner.options().control_margin_m;
  for (const double distance : {0.5 * margin, 0.95 * margin}) {
    PlannerState state;
    state.position = Eigen::Vector3d(0.2 + distance, 2.0, 1.0);
    state.velocity = Eigen::Vector3d(-0.1, 0.0, 0.0);  // 1.7 mm to brake at 3 m/s², more on the hull
    const SampledPath target{{0.0, 10.0}, {{2.0, 2.0, 0.2}, {2.0, 2.0, 0.2}}};
    const PlanResult result = planner.plan(state, target, grid);
    ASSERT_TRUE(result.ok()) << distance << ": " << result.message;
    // It turns within what the face leaves it: never past the original face.
    for (double t = 0.0; t <= result.trajectory.endTime(); t += 0.005) {
      EXPECT_GE(result.trajectory.evaluate(t).x(), 0.2 - 1e-6) << distance << " t " << t;
    }
  }
}

// obstacle_course_2ms_arcs seed 4 at 2.8 s: the UAV at 2.7 m/s past the first corner,
// heading for the room's south wall 0.7 m away, the target's prediction ending in the
// UAV's cube (there a turn predicted to circle back; here a target that stops). Every
// stretch of the one-cube plan was infeasible (p1 and p2 of the first segment left the
// cube) and the stop fallback flew the UAV past the corner; split, the plan is made.
TEST(TrackingPlanner, AFastStartTowardsAWallPlansWithoutFallingBack) {
  const scenario::Scenario s = scenario::loadBuiltinScenario("obstacle_course_2ms_arcs");
  const map::VoxelGrid grid = scenarioGrid(s);
  TrackingPlanner planner(optionsFor(s));
  PlannerState state;
  state.time = 2.8;
  state.position = Eigen::Vector3d(3.502, -2.596, 1.722);
  state.velocity = Eigen::Vector3d(2.0, -1.811, -0.004);
  state.acceleration = Eigen::Vector3d(0.56, 2.244, -0.088);
  SampledPath target;
  for (double t = 0.0; t <= planner.options().longestDuration() + 1e-9; t += 0.1) {
    target.times.push_back(state.time + t);
    target.positions.emplace_back(std::min(3.99 + 2.0 * t, 4.4), -2.7, 0.2);
  }
  const PlanResult result = planner.plan(state, target, grid, 1.0);
  ASSERT_TRUE(result.ok()) << result.message;
  expectStartsAtTheState(result, state);
  EXPECT_GT(result.trajectory.segments().size(), result.corridor.boxes.size());
  ASSERT_EQ(result.segment_cubes.size(), result.trajectory.segments().size());
  // The first segment split: a short piece and the rest in the first cube.
  EXPECT_EQ(result.segment_cubes[0], result.segment_cubes[1]);
  EXPECT_LT(result.qp_input.durations[0], result.qp_input.durations[1]);
  // The control: with no piece allowed shorter than the plan, nothing splits and the
  // planner ends in the fallback, as it did.
  TrackingPlannerOptions unsplit = optionsFor(s);
  unsplit.boundary_split.min_duration_s = 1e9;
  TrackingPlanner unsplit_planner(unsplit);
  const PlanResult fallback = unsplit_planner.plan(state, target, grid, 1.0);
  EXPECT_EQ(fallback.status, PlanStatus::kFallback) << fallback.message;
  EXPECT_EQ(fallback.time_stretches, unsplit.max_time_stretches + 1);
}

// A replan of paper_open_room at 10 s, the UAV at rest near the target plus offset.
class OpenRoomReplan : public ::testing::Test {
 protected:
  const scenario::Scenario s = scenario::loadBuiltinScenario("paper_open_room");
  const map::VoxelGrid grid = scenarioGrid(s);
  TrackingPlanner planner{optionsFor(s)};
  const SampledPath target = system::scenarioTargetPath(s);
  PlannerState state = restingAt(10.0, target.at(10.0) + s.tracking.offset + Eigen::Vector3d(-0.3, 0.2, 0.0));

  static PlannerState restingAt(double time, const Eigen::Vector3d& position) {
    PlannerState resting;
    resting.time = time;
    resting.position = position;
    return resting;
  }
};

// A shorter horizon of the call: the trajectory meets the target that much sooner, where
// the target will be then (the limits reach it well within either horizon here).
TEST_F(OpenRoomReplan, AShorterHorizonEndsSooner) {
  for (double horizon : {1.0, 2.0, 3.0}) {
    const PlanResult result = planner.plan(state, target, grid, horizon);
    ASSERT_TRUE(result.ok()) << horizon << ": " << result.message;
    EXPECT_EQ(result.time_stretches, 0);
    EXPECT_EQ(result.message, "");  // an ok replan carries no failure text
    EXPECT_NEAR(result.trajectory.endTime() - state.time, horizon, 1e-9) << horizon;
    const Eigen::Vector3d goal = target.at(state.time + horizon) + s.tracking.offset;
    EXPECT_LT((result.trajectory.evaluate(result.trajectory.endTime()) - goal).norm(), 0.1) << horizon;
  }
}

// The target stands under the west edge of a shelf board: the point above it is inside the
// board. The plan ends at a free point from which the camera sees the target, instead of
// A*'s nearest free voxel; with relocation off, the goal only moves as A* moves it.
TEST(TrackingPlanner, ABlockedGoalMovesToAPointThatSeesTheTarget) {
  map::VoxelGrid grid(AxisBox{Eigen::Vector3d(-1, -1, 0), Eigen::Vector3d(4, 3, 2.5)}, 0.1);
  grid.addBox(AxisBox{Eigen::Vector3d(1.8, -1, 0.9), Eigen::Vector3d(3, 3, 1.1)});
  grid.inflate(0.2);
  const Eigen::Vector3d target(1.95, 1.0, 0.2);
  const SampledPath still{{0.0, 10.0}, {target, target}};
  TrackingPlannerOptions options;
  options.visibility.tan_half_fov = 0.75;
  options.visibility.half_width_m = 0.3;
  PlannerState state;
  state.position = Eigen::Vector3d(0.0, 1.0, 1.0);
  const PlanResult moved = TrackingPlanner(options).plan(state, still, grid);
  ASSERT_TRUE(moved.ok()) << moved.message;
  EXPECT_TRUE(moved.goal_relocated);
  const Eigen::Vector3d end = moved.trajectory.evaluate(moved.trajectory.endTime());
  EXPECT_TRUE(seesTarget(grid, end, target, options.visibility.tan_half_fov)) << end.transpose();
  options.visibility.tan_half_fov = 0.0;
  const PlanResult unmoved = TrackingPlanner(options).plan(state, still, grid);
  EXPECT_FALSE(unmoved.goal_relocated);
  EXPECT_TRUE(!unmoved.ok() || unmoved.path.goal_moved);
}

// A climb raises where the plan ends by as much; a negative one is refused.
TEST_F(OpenRoomReplan, AClimbRaisesThePlan) {
  const PlanResult level = planner.plan(state, target, grid, 2.0);
  const PlanResult raised = planner.plan(state, target, grid, 2.0, 0.5);
  ASSERT_TRUE(level.ok() && raised.ok()) << level.message << raised.message;
  const double rise = raised.trajectory.evaluate(raised.trajectory.endTime()).z() -
                      level.trajectory.evaluate(level.trajectory.endTime()).z();
  EXPECT_NEAR(rise, 0.5, 1e-6);
  EXPECT_EQ(planner.plan(state, target, grid, 2.0, -0.1).status, PlanStatus::kInvalidInput);
}

// The band keeps a margin of margin_sigmas of the prediction's σ at each of its samples
// (the loop's predictions carry σ), and none for a path without σ (a nominal route).
TEST_F(OpenRoomReplan, TheBandsMarginsAreThePredictionsSigmas) {
  SampledPath uncertain = target;
  for (const double t : uncertain.times) uncertain.sigmas_m.push_back(0.05 + 0.1 * std::max(0.0, t - state.time));
  const PlanResult margined = planner.plan(state, uncertain, grid, 2.0);
  ASSERT_TRUE(margined.ok()) << margined.message;
  ASSERT_TRUE(margined.qp_input.visibility.has_value());
  const VisibilityBand& band = *margined.qp_input.visibility;
  ASSERT_EQ(band.margins_m.size(), band.times.size());
  ASSERT_FALSE(band.times.empty());
  const double sigmas = planner.options().visibility.margin_sigmas;
  for (std::size_t k = 0; k < band.times.size(); ++k) {
    EXPECT_NEAR(band.margins_m[k], sigmas * (0.05 + 0.1 * band.times[k]), 1e-9) << k;
  }
  const PlanResult unmargined = planner.plan(state, target, grid, 2.0);
  ASSERT_TRUE(unmargined.ok() && unmargined.qp_input.visibility.has_value());
  EXPECT_TRUE(unmargined.qp_input.visibility->margins_m.empty());
}

TEST(TrackingPlanner, RejectsInvalidInput) {
  map::VoxelGrid grid(AxisBox{Eigen::Vector3d::Zero(), Eigen::Vector3d(4, 2, 2)}, 0.1);
  grid.inflate(0.2);
  TrackingPlanner planner;
  PlannerState state;
  state.position = Eigen::Vector3d(1, 1, 1);
  EXPECT_EQ(planner.plan(state, SampledPath{}, grid).status, PlanStatus::kInvalidInput);
  state.velocity.x() = NAN;
  EXPECT_EQ(planner.plan(state, SampledPath{{0.0}, {{2, 1, 0.2}}}, grid).status, PlanStatus::kInvalidInput);
  EXPECT_EQ(planner.plan(PlannerState{}, SampledPath{{1.0, 0.5}, {{2, 1, 0.2}, {2, 1, 0.2}}}, grid).status,
            PlanStatus::kInvalidInput);  // times must increase
  // A horizon of the call outside (0, options.horizon].
  const SampledPath still{{0.0, 5.0}, {{2, 1, 0.2}, {2, 1, 0.2}}};
  PlannerState resting;
  resting.position = Eigen::Vector3d(1, 1, 1);
  EXPECT_EQ(planner.plan(resting, still, grid, 0.0).status, PlanStatus::kInvalidInput);
  EXPECT_EQ(planner.plan(resting, still, grid, planner.options().horizon + 0.1).status, PlanStatus::kInvalidInput);
  EXPECT_TRUE(planner.plan(resting, still, grid, planner.options().horizon).ok());
  TrackingPlannerOptions bad;
  bad.horizon = -1.0;
  EXPECT_EQ(TrackingPlanner(bad).plan(PlannerState{}, SampledPath{{0.0}, {{2, 1, 0.2}}}, grid).status,
            PlanStatus::kInvalidInput);
  bad = {};
  bad.control_margin_m = -0.01;
  std::string error;
  EXPECT_FALSE(bad.isValid(&error));
  EXPECT_NE(error.find("control_margin"), std::string::npos) << error;
  bad = {};
  bad.boundary_split.room_share = 0.0;
  EXPECT_FALSE(bad.isValid(&error));
  bad = {};
  bad.stretch_memory_s = -0.1;
  EXPECT_FALSE(bad.isValid(&error));
  EXPECT_NE(error.find("stretch_memory"), std::string::npos) << error;
}

// The next state at 10 Hz of a UAV that follows its plan exactly.
PlannerState followFor(const BezierTrajectory& trajectory, double dt) {
  PlannerState next;
  next.time = trajectory.startTime() + dt;
  next.position = trajectory.evaluate(next.time);
  next.velocity = trajectory.evaluate(next.time, 1);
  next.acceleration = trajectory.evaluate(next.time, 2);
  return next;
}

// paper_obstacles at 15 s from the UAV's start at rest (as bench_planner's
// BM_StretchReplans): the target is behind the wall and the first replan needs two
// stretches. A replan 0.1 s later starts one level lower (two QPs instead of three), and
// each plans exactly the trajectory a planner without the memory plans from the same state
// whenever the levels skipped stay infeasible.
TEST(TrackingPlanner, AReplanStartsAtTheLastReplansStretch) {
  const scenario::Scenario s = scenario::loadBuiltinScenario("paper_obstacles");
  const map::VoxelGrid grid = scenarioGrid(s);
  const SampledPath target = system::scenarioTargetPath(s);
  TrackingPlanner remembering(optionsFor(s));
  TrackingPlanner forgetful(forgetfulOptionsFor(s));
  PlannerState state;
  state.time = 15.0;
  state.position = s.uav.start_position;
  int attempts_remembering = 0;
  int attempts_forgetful = 0;
  for (int k = 0; k < 6; ++k) {
    const PlanResult with = remembering.plan(state, target, grid);
    const PlanResult without = forgetful.plan(state, target, grid);
    ASSERT_TRUE(with.ok() && without.ok()) << "replan " << k << ": " << with.message << " / " << without.message;
    EXPECT_EQ(without.qp_attempts, without.time_stretches + 1);
    if (k == 0) {
      EXPECT_EQ(with.time_stretches, 2);  // the premise: this start needs two stretches
      EXPECT_EQ(with.qp_attempts, 3);     // and the first replan has nothing to remember
    }
    if (k == 1) {
      EXPECT_EQ(with.qp_attempts, 2);  // levels 1 and 2
    }
    // From the third replan on, level 1 is proven infeasible by refitting the certificate
    // of the last replan's (farkas_refit.hpp), with the same plans as above.
    if (k >= 2) {
      EXPECT_EQ(with.qp_refits, 1) << "replan " << k;
    }
    ASSERT_EQ(with.time_stretches, without.time_stretches) << "replan " << k;
    ASSERT_EQ(with.trajectory.segments().size(), without.trajectory.segments().size());
    for (std::size_t j = 0; j < with.trajectory.segments().size(); ++j) {
      EXPECT_EQ(with.trajectory.segments()[j].control_points, without.trajectory.segments()[j].control_points);
    }
    attempts_remembering += with.qp_attempts;
    attempts_forgetful += without.qp_attempts;
    state = followFor(without.trajectory, 0.1);
  }
  EXPECT_LT(attempts_remembering, attempts_forgetful);
  // The same replan repeated, one after a pause longer than the memory, one over another
  // horizon: each starts at level 0, so tries every level up to the one it needs.
  auto startsAtZero = [](const PlanResult& result) { return result.ok() && result.qp_attempts == result.time_stretches + 1; };
  ASSERT_TRUE(remembering.plan(state, target, grid).ok());
  EXPECT_TRUE(startsAtZero(remembering.plan(state, target, grid)));
  PlannerState later = state;
  later.time += 2.0 * remembering.options().stretch_memory_s;
  EXPECT_TRUE(startsAtZero(remembering.plan(later, target, grid)));
  later.time += 0.1;
  EXPECT_TRUE(startsAtZero(remembering.plan(later, target, grid, 0.8 * remembering.options().horizon)));
}

// A remembered start one level below the last replan's that is feasible at once: the
// levels below it are tried too while they stay feasible, so that the plan is the one a
// replan from level 0 finds (the 2 m/s course lost the target for 0.5 s behind a
// corner when replans stayed one level above it).
TEST(TrackingPlanner, AFeasibleRememberedStartGoesDownToTheLowestFeasibleLevel) {
  const scenario::Scenario s = scenario::loadBuiltinScenario("paper_obstacles");
  const map::VoxelGrid grid = scenarioGrid(s);
  const SampledPath target = system::scenarioTargetPath(s);
  TrackingPlanner remembering(optionsFor(s));
  TrackingPlanner forgetful(forgetfulOptionsFor(s));
  PlannerState stretched;
  stretched.time = 15.0;
  stretched.position = s.uav.start_position;
  const PlanResult first = remembering.plan(stretched, target, grid);
  ASSERT_TRUE(first.ok()) << first.message;
  ASSERT_EQ(first.time_stretches, 2);  // the premise: the next replan starts at level 1
  // 0.1 s later, a target that stands 0.3 m from below the UAV: no stretch needed.
  PlannerState easy;
  easy.time = 15.1;
  easy.position = s.uav.start_position;
  SampledPath standing;
  for (double t = 0.0; t <= remembering.options().longestDuration() + 0.1; t += 0.1) {
    standing.times.push_back(easy.time + t);
    standing.positions.push_back(easy.position - optionsFor(s).offset + Eigen::Vector3d(0.3, 0.0, 0.0));
  }
  const PlanResult without = forgetful.plan(easy, standing, grid);
  ASSERT_TRUE(without.ok()) << without.message;
  ASSERT_EQ(without.time_stretches, 0);
  const PlanResult with = remembering.plan(easy, standing, grid);
  ASSERT_TRUE(with.ok()) << with.message;
  EXPECT_EQ(with.time_stretches, 0);
  EXPECT_EQ(with.qp_attempts, 2);  // level 1 (the memory's start), then level 0
  EXPECT_EQ(with.message, "");
  ASSERT_EQ(with.trajectory.segments().size(), without.trajectory.segments().size());
  for (std::size_t j = 0; j < with.trajectory.segments().size(); ++j) {
    EXPECT_EQ(with.trajectory.segments()[j].control_points, without.trajectory.segments()[j].control_points);
  }
}

}  // namespace
}  // namespace quadtrack::planning
