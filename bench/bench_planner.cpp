// One full tracking replan (A* + corridor + time allocation + QP ×3 + verification) on the
// paper scenarios, with the UGV's true future path as the prediction; with the visibility
// band (the default) and, as the baseline in the same run, without it.

#include <benchmark/benchmark.h>

#include <string>

#include "system/planning_map.hpp"
#include "system/target_path.hpp"
#include "planning/tracking_planner.hpp"
#include "scenario/scenario.hpp"

namespace {

using namespace quadtrack;

void BM_TrackingReplan(benchmark::State& state) {
  const char* name = state.range(0) == 0 ? "paper_obstacles" : "paper_open_room";
  const bool band = state.range(1) == 1;
  const scenario::Scenario s = scenario::loadBuiltinScenario(name);
  const map::VoxelGrid grid = system::buildPlanningMap(s);
  planning::TrackingPlannerOptions options = system::trackingPlannerOptions(s);
  if (!band) options.visibility.half_width_m = 0.0;
  planning::TrackingPlanner planner(options);
  const planning::SampledPath target = system::scenarioTargetPath(s);
  planning::PlannerState start;
  start.position = s.uav.start_position;
  double qp_ms = 0.0;
  for (auto _ : state) {
    const planning::PlanResult result = planner.plan(start, target, grid);
    if (!result.ok()) {
      state.SkipWithError(result.message.c_str());
      return;
    }
    qp_ms = result.timing_ms.qp;
    benchmark::DoNotOptimize(result);
  }
  state.SetLabel(std::string(name) + (band ? " band" : " no band"));
  state.counters["qp_ms"] = qp_ms;
}

BENCHMARK(BM_TrackingReplan)->ArgsProduct({{0, 1}, {0, 1}})->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
