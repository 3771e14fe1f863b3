// One full tracking replan (A* + corridor + time allocation + QP ×3 + verification) on the
// paper scenarios, with the UGV's true future path as the prediction; with the visibility
// band and its margins (as in the loop, whose predictions carry σ), with the band alone
// (a prediction without σ), and, as the baseline in the same run, without either. And the
// replan that used to fail at every time stretch: a fast start towards a wall. The same
// replans by a fresh planner (BM_FirstReplan, the cold start), and replans that need a
// time stretch as the loop makes them (BM_StretchReplans).

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "system/planning_map.hpp"
#include "system/target_path.hpp"
#include "planning/tracking_planner.hpp"
#include "scenario/scenario.hpp"

namespace {

using namespace quadtrack;

// The scenario, map, options and prediction of BM_TrackingReplan's case (scenario, band).
struct ReplanCase {
  explicit ReplanCase(const benchmark::State& state)
      : name(state.range(0) == 0 ? "paper_obstacles" : "paper_open_room"),
        band(static_cast<int>(state.range(1))),  // 0: none, 1: band, 2: band and margins
        s(scenario::loadBuiltinScenario(name)),
        grid(system::buildPlanningMap(s)),
        options(system::trackingPlannerOptions(s)),
        target(system::scenarioTargetPath(s)) {
    if (band == 0) options.visibility.half_width_m = 0.0;
    if (band == 2) {
      // σ as the loop's EKF grows it from a detection (σ 0.03 m) under white acceleration
      // noise q_a = 0.05 m²/s³: σ² = 0.03² + q_a·t³/3.
      for (const double t : target.times) target.sigmas_m.push_back(std::sqrt(0.03 * 0.03 + 0.05 * t * t * t / 3.0));
    }
    start.position = s.uav.start_position;
  }
  std::string label() const {
    const char* labels[] = {" no band", " band", " band+margins"};
    return std::string(name) + labels[band];
  }

  const char* name;
  int band;
  scenario::Scenario s;
  map::VoxelGrid grid;
  planning::TrackingPlannerOptions options;
  planning::SampledPath target;
  planning::PlannerState start;
};

void BM_TrackingReplan(benchmark::State& state) {
  const ReplanCase c(state);
  planning::TrackingPlanner planner(c.options);
  double qp_ms = 0.0;
  for (auto _ : state) {
    const planning::PlanResult result = planner.plan(c.start, c.target, c.grid);
    if (!result.ok()) {
      state.SkipWithError(result.message.c_str());
      return;
    }
    qp_ms = result.timing_ms.qp;
    benchmark::DoNotOptimize(result);
  }
  state.SetLabel(c.label());
  state.counters["qp_ms"] = qp_ms;
}

BENCHMARK(BM_TrackingReplan)->ArgsProduct({{0, 1}, {0, 1, 2}})->Unit(benchmark::kMillisecond);

// The same replan by a planner made for it (the first replan of a run, "cold"): A*'s
// node array is mapped at its first search, the solvers' work arrays sized at their
// first QP. Timed with the planner's construction; compare with BM_TrackingReplan.
void BM_FirstReplan(benchmark::State& state) {
  const ReplanCase c(state);
  for (auto _ : state) {
    planning::TrackingPlanner planner(c.options);
    const planning::PlanResult result = planner.plan(c.start, c.target, c.grid);
    if (!result.ok()) {
      state.SkipWithError(result.message.c_str());
      return;
    }
    benchmark::DoNotOptimize(result);
  }
  state.SetLabel(c.label());
}

BENCHMARK(BM_FirstReplan)->ArgsProduct({{0, 1}, {0, 1, 2}})->Unit(benchmark::kMillisecond);

// obstacle_course_2ms_arcs seed 4 at 2.8 s (as TrackingPlanner.AFastStartTowardsAWall-
// PlansWithoutFallingBack): the UAV at 2.7 m/s, 0.7 m from the room's wall, the target's
// prediction ending in the UAV's cube. Without the boundary split every time stretch was
// infeasible and the replan ended in the stop fallback. Counters: ok (1 when a tracking
// trajectory was planned) and the time stretches it took.
void BM_FastStartTowardsAWall(benchmark::State& state) {
  const scenario::Scenario s = scenario::loadBuiltinScenario("obstacle_course_2ms_arcs");
  const map::VoxelGrid grid = system::buildPlanningMap(s);
  planning::TrackingPlanner planner(system::trackingPlannerOptions(s));
  planning::PlannerState start;
  start.time = 2.8;
  start.position = Eigen::Vector3d(3.502, -2.596, 1.722);
  start.velocity = Eigen::Vector3d(2.0, -1.811, -0.004);
  start.acceleration = Eigen::Vector3d(0.56, 2.244, -0.088);
  planning::SampledPath target;
  for (double t = 0.0; t <= planner.options().longestDuration() + 1e-9; t += 0.1) {
    target.times.push_back(start.time + t);
    target.positions.emplace_back(std::min(3.99 + 2.0 * t, 4.4), -2.7, 0.2);
  }
  planning::PlanResult result;
  for (auto _ : state) {
    result = planner.plan(start, target, grid, 1.0);
    benchmark::DoNotOptimize(result);
  }
  state.counters["ok"] = result.ok() ? 1.0 : 0.0;
  state.counters["stretches"] = result.time_stretches;
}

BENCHMARK(BM_FastStartTowardsAWall)->Unit(benchmark::kMillisecond);

// Replans that need a time stretch, as the loop makes them: ten replans at 10 Hz, each
// from the state of the previous trajectory 0.1 s on (a UAV that follows its plan
// exactly), with the UGV's true future path as the prediction, starting at rest at the
// scenario's start (as `quadtrack plan SCENARIO --time T`): paper_obstacles at 15 s (two
// stretches: the target is behind the wall) and obstacle_course_2ms at 2.5 s (one or two).
// The time is that of all ten. Counters: the mean stretch level of the plans, A*'s and the
// QP stage's time per replan, and ok (1 when every replan planned a tracking trajectory).
void BM_StretchReplans(benchmark::State& state) {
  const char* name = state.range(0) == 0 ? "paper_obstacles" : "obstacle_course_2ms";
  const double start_time = state.range(0) == 0 ? 15.0 : 2.5;
  constexpr int kReplans = 10;
  const scenario::Scenario s = scenario::loadBuiltinScenario(name);
  const map::VoxelGrid grid = system::buildPlanningMap(s);
  const planning::SampledPath target = system::scenarioTargetPath(s);
  planning::TrackingPlanner planner(system::trackingPlannerOptions(s));
  double stretches = 0.0;
  double astar_ms = 0.0;
  double qp_ms = 0.0;
  bool ok = true;
  for (auto _ : state) {
    planning::PlannerState start;
    start.time = start_time;
    start.position = s.uav.start_position;
    stretches = astar_ms = qp_ms = 0.0;
    for (int k = 0; k < kReplans; ++k) {
      const planning::PlanResult result = planner.plan(start, target, grid);
      ok = ok && result.ok();
      if (result.trajectory.empty()) break;
      stretches += result.time_stretches;
      astar_ms += result.timing_ms.astar;
      qp_ms += result.timing_ms.qp;
      start.time += 0.1;
      start.position = result.trajectory.evaluate(start.time);
      start.velocity = result.trajectory.evaluate(start.time, 1);
      start.acceleration = result.trajectory.evaluate(start.time, 2);
    }
  }
  state.SetLabel(name);
  state.SetItemsProcessed(state.iterations() * kReplans);
  state.counters["mean_stretches"] = stretches / kReplans;
  state.counters["astar_ms"] = astar_ms / kReplans;  // per replan, of the last ten
  state.counters["qp_ms"] = qp_ms / kReplans;
  state.counters["ok"] = ok ? 1.0 : 0.0;
}

BENCHMARK(BM_StretchReplans)->DenseRange(0, 1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
