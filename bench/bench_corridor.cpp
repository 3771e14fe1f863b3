// A* + flight corridor on the paper scenarios and on a Btraj-scale random map. Baselines
// measured in the same run: A* expanding every neighbour (no jump points) and a plain
// Dijkstra over the same graph.

#include <benchmark/benchmark.h>

#include <optional>

#include "system/planning_map.hpp"
#include "planning/astar.hpp"
#include "planning/corridor.hpp"
#include "scenario/scenario.hpp"
#include "support/random_maps.hpp"
#include "support/reference_dijkstra.hpp"

namespace {

using namespace quadtrack;

struct Problem {
  map::VoxelGrid grid;
  Eigen::Vector3d from;
  Eigen::Vector3d to;
};

// The CLI's default query: from the UAV start to the target's last waypoint plus offset.
Problem scenarioProblem(const std::string& name) {
  const scenario::Scenario s = scenario::loadBuiltinScenario(name);
  return {system::buildPlanningMap(s), s.uav.start_position, scenario::trackingGoal(s)};
}

const Problem& problem(int which) {
  static const Problem kObstacles = scenarioProblem("paper_obstacles");
  static const Problem kOpenRoom = scenarioProblem("paper_open_room");
  static const Problem kBtraj{test::btrajScaleGrid(520), {-24.0, -24.0, 1.0}, {24.0, 24.0, 1.0}};
  switch (which) {
    case 0: return kObstacles;
    case 1: return kOpenRoom;
    default: return kBtraj;
  }
}

const char* problemName(int which) {
  static const char* kNames[] = {"paper_obstacles", "paper_open_room", "btraj_50m_520_boxes"};
  return kNames[which];
}

// The A* path of a problem, or nullopt (and the benchmark marked failed) when there is none.
std::optional<planning::PathResult> referencePath(const Problem& p, benchmark::State& state) {
  planning::AStarPlanner planner;
  planning::PathResult path = planner.search(p.grid, p.from, p.to);
  if (path.ok()) return path;
  state.SkipWithError(path.message.c_str());
  return std::nullopt;
}

void BM_AStarAndCorridor(benchmark::State& state) {
  const Problem& p = problem(static_cast<int>(state.range(0)));
  planning::AStarPlanner planner;
  std::size_t boxes = 0;
  std::size_t expansions = 0;
  for (auto _ : state) {
    const planning::PathResult path = planner.search(p.grid, p.from, p.to);
    if (!path.ok()) {
      state.SkipWithError(path.message.c_str());
      return;
    }
    const planning::CorridorResult corridor = planning::buildCorridor(p.grid, path.voxels);
    boxes = corridor.corridor.boxes.size();
    expansions = path.expansions;
    benchmark::DoNotOptimize(corridor);
  }
  state.SetLabel(problemName(static_cast<int>(state.range(0))));
  state.counters["boxes"] = static_cast<double>(boxes);
  state.counters["expansions"] = static_cast<double>(expansions);
}

void BM_AStarOnly(benchmark::State& state) {
  const Problem& p = problem(static_cast<int>(state.range(0)));
  planning::AStarPlanner planner;
  for (auto _ : state) benchmark::DoNotOptimize(planner.search(p.grid, p.from, p.to));
  state.SetLabel(problemName(static_cast<int>(state.range(0))));
}

// Baseline: the same A* with every neighbour expanded (jump points off).
void BM_AStarPlainBaseline(benchmark::State& state) {
  const Problem& p = problem(static_cast<int>(state.range(0)));
  planning::AStarOptions options;
  options.jump_points = false;
  planning::AStarPlanner planner(options);
  for (auto _ : state) benchmark::DoNotOptimize(planner.search(p.grid, p.from, p.to));
  state.SetLabel(problemName(static_cast<int>(state.range(0))));
}

void BM_CorridorOnly(benchmark::State& state) {
  const Problem& p = problem(static_cast<int>(state.range(0)));
  const std::optional<planning::PathResult> path = referencePath(p, state);
  if (!path) return;
  for (auto _ : state) benchmark::DoNotOptimize(planning::buildCorridor(p.grid, path->voxels));
  state.SetLabel(problemName(static_cast<int>(state.range(0))));
}

// Baseline: Dijkstra explores every node nearer than the goal.
void BM_DijkstraBaseline(benchmark::State& state) {
  const Problem& p = problem(static_cast<int>(state.range(0)));
  const std::optional<planning::PathResult> path = referencePath(p, state);
  if (!path) return;
  for (auto _ : state) {
    benchmark::DoNotOptimize(test::referenceShortestPathCost(p.grid, path->voxels.front(), path->voxels.back()));
  }
  state.SetLabel(problemName(static_cast<int>(state.range(0))));
}

void BM_BuildPlanningMap(benchmark::State& state) {
  const scenario::Scenario s = scenario::loadBuiltinScenario("paper_obstacles");
  for (auto _ : state) benchmark::DoNotOptimize(system::buildPlanningMap(s));
}

BENCHMARK(BM_AStarAndCorridor)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_AStarOnly)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_AStarPlainBaseline)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CorridorOnly)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DijkstraBaseline)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BuildPlanningMap)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
