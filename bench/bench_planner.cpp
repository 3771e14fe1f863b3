// One full tracking replan (A* + corridor + time allocation + QP ×3 + verification) on the
// paper scenarios, with the UGV's true future path as the prediction.

#include <benchmark/benchmark.h>

#include "apps/planning_map.hpp"
#include "planning/tracking_planner.hpp"
#include "scenario/scenario.hpp"

namespace {

using namespace quadtrack;

// The UGV's true path: the waypoints at constant speed, sampled every 0.1 s.
planning::SampledPath targetPath(const scenario::Scenario& s) {
  planning::SampledPath path;
  const double z = s.world.bounds.min.z() + s.target.height;
  double t = 0.0;
  for (std::size_t i = 0; i < s.target.waypoints.size(); ++i) {
    const Eigen::Vector2d to = s.target.waypoints[i];
    if (i == 0) {
      path.times.push_back(0.0);
      path.positions.emplace_back(to.x(), to.y(), z);
      continue;
    }
    const Eigen::Vector2d from = s.target.waypoints[i - 1];
    const int steps = std::max(1, static_cast<int>((to - from).norm() / (0.1 * s.target.speed)));
    for (int k = 1; k <= steps; ++k) {
      const Eigen::Vector2d p = from + (to - from) * k / steps;
      t += (to - from).norm() / steps / s.target.speed;
      path.times.push_back(t);
      path.positions.emplace_back(p.x(), p.y(), z);
    }
  }
  return path;
}

void BM_TrackingReplan(benchmark::State& state) {
  const char* name = state.range(0) == 0 ? "paper_obstacles" : "paper_open_room";
  const scenario::Scenario s = scenario::loadBuiltinScenario(name);
  const map::VoxelGrid grid = apps::buildPlanningMap(s);
  planning::TrackingPlannerOptions options;
  options.offset = s.tracking.offset;
  options.qp.weight_tracking = s.tracking.weight_tracking;
  options.qp.weight_length = s.tracking.weight_length;
  options.qp.max_velocity = s.uav.max_velocity;
  options.qp.max_acceleration = s.uav.max_acceleration;
  planning::TrackingPlanner planner(options);
  const planning::SampledPath target = targetPath(s);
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
  state.SetLabel(name);
  state.counters["qp_ms"] = qp_ms;
}

BENCHMARK(BM_TrackingReplan)->DenseRange(0, 1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
