// One full tracking replan (A* + corridor + time allocation + QP ×3 + verification) on the
// paper scenarios, with the UGV's true future path as the prediction; with the visibility
// band and its margins (as in the loop, whose predictions carry σ), with the band alone
// (a prediction without σ), and, as the baseline in the same run, without either.

#include <benchmark/benchmark.h>

#include <cmath>
#include <string>

#include "system/planning_map.hpp"
#include "system/target_path.hpp"
#include "planning/tracking_planner.hpp"
#include "scenario/scenario.hpp"

namespace {

using namespace quadtrack;

void BM_TrackingReplan(benchmark::State& state) {
  const char* name = state.range(0) == 0 ? "paper_obstacles" : "paper_open_room";
  const int band = static_cast<int>(state.range(1));  // 0: none, 1: band, 2: band and margins
  const scenario::Scenario s = scenario::loadBuiltinScenario(name);
  const map::VoxelGrid grid = system::buildPlanningMap(s);
  planning::TrackingPlannerOptions options = system::trackingPlannerOptions(s);
  if (band == 0) options.visibility.half_width_m = 0.0;
  planning::TrackingPlanner planner(options);
  planning::SampledPath target = system::scenarioTargetPath(s);
  if (band == 2) {
    // σ as the loop's EKF grows it from a detection (σ 0.03 m) under white acceleration
    // noise q_a = 0.05 m²/s³: σ² = 0.03² + q_a·t³/3.
    for (const double t : target.times) target.sigmas_m.push_back(std::sqrt(0.03 * 0.03 + 0.05 * t * t * t / 3.0));
  }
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
  const char* labels[] = {" no band", " band", " band+margins"};
  state.SetLabel(std::string(name) + labels[band]);
  state.counters["qp_ms"] = qp_ms;
}

BENCHMARK(BM_TrackingReplan)->ArgsProduct({{0, 1}, {0, 1, 2}})->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
