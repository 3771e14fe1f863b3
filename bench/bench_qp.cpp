// Our interior-point QP solver against Ipopt (with MUMPS) on the same Bézier axis QPs, so
// that their ratio can be read off one run: the three axis QPs of a replan on the built-in
// paper_obstacles scenario and a few random corridor problems. Then the growth with the
// number of segments M on a chain of overlapping cubes, ours (BM_QpSegments: the solve is
// banded, so time should grow about linearly; compare M = 64 with M = 4) and Ipopt's.
// And ours alone on the 36 committed QP dumps of scripts/dump-qp-set.sh (BM_QpDumped), the
// set on which builds of different commits are compared.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "system/planning_map.hpp"
#include "system/target_path.hpp"
#include "planning/astar.hpp"
#include "planning/bezier_qp.hpp"
#include "planning/corridor.hpp"
#include "planning/qp/qp_json.hpp"
#include "planning/qp/qp_solver.hpp"
#include "planning/time_allocation.hpp"
#include "planning/tracking_planner.hpp"
#include "scenario/scenario.hpp"
#include "support/ipopt_qp.hpp"
#include "support/random_maps.hpp"

namespace {

using namespace quadtrack;

// One benchmark problem, with the solver options its planner would use.
struct NamedQp {
  std::string name;
  planning::qp::QpProblem problem;
  planning::qp::QpSolverOptions solver;
};

// The three axis QPs TrackingPlanner solved last in one replan from the UAV's start, at
// rest, at 5 s on the target's path (as `quadtrack plan paper_obstacles --time 5`): at 0 s
// the target is still near the UAV and the corridor is a single cube.
void addReplanQps(std::vector<NamedQp>& problems) {
  const scenario::Scenario s = scenario::loadBuiltinScenario("paper_obstacles");
  const map::VoxelGrid grid = system::buildPlanningMap(s);
  planning::TrackingPlanner planner(system::trackingPlannerOptions(s));
  planning::PlannerState start;
  start.time = 5.0;
  start.position = s.uav.start_position;
  const planning::PlanResult result = planner.plan(start, system::scenarioTargetPath(s), grid);
  if (result.qp_input.boxes.empty()) return;  // the benchmarks then report the problem missing
  for (int axis = 0; axis < 3; ++axis) {
    problems.push_back({fmt::format("paper_obstacles M={} {}", result.qp_input.boxes.size(), "xyz"[axis]),
                        planning::buildAxisQp(result.qp_input, planner.options().qp, axis),
                        planner.options().qp.solver});
  }
}

// One random corridor problem: A* between random free voxels at least 5 m apart in a
// seeded random world, its corridor, allocated times, from rest to rest, no tracking term.
void addRandomCorridorQp(std::vector<NamedQp>& problems, std::uint32_t seed, int axis) {
  std::mt19937 rng(seed);
  test::RandomWorldSpec spec;
  spec.bounds = common::AxisBox{Eigen::Vector3d(0.0, 0.0, 0.0), Eigen::Vector3d(10.0, 10.0, 3.0)};
  spec.box_count = 30;
  spec.min_box_edge = 0.4;
  spec.max_box_edge = 1.6;
  const map::VoxelGrid grid = test::randomWorldGrid(rng, spec);
  planning::AStarPlanner astar;
  for (int attempt = 0; attempt < 50; ++attempt) {
    const Eigen::Vector3d start = grid.voxelCenter(test::randomFreeVoxel(rng, grid));
    const Eigen::Vector3d goal = grid.voxelCenter(test::randomFreeVoxel(rng, grid));
    if ((goal - start).norm() < 5.0) continue;
    const planning::PathResult path = astar.search(grid, start, goal);
    if (!path.ok()) continue;
    const planning::CorridorResult corridor = planning::buildCorridor(grid, path.voxels);
    if (!corridor.ok() || corridor.corridor.boxes.size() < 2) continue;
    planning::BezierQpOptions options;
    options.weight_tracking = 0.0;
    planning::BezierQpInput input;
    std::vector<Eigen::Vector3d> waypoints{path.points_world.front()};
    for (std::size_t k = 0; k < corridor.corridor.boxes.size(); ++k) {
      input.boxes.push_back(corridor.corridor.boxes[k].box);
      if (k > 0) waypoints.push_back(path.points_world[corridor.corridor.boxes[k].path_begin - 1]);
    }
    waypoints.push_back(path.points_world.back());
    planning::TimeAllocationOptions timing;  // 60 % of the limits, as TrackingPlanner
    timing.max_speed = 0.6 * options.max_velocity;
    timing.max_acceleration = 0.6 * options.max_acceleration;
    input.durations = planning::allocateSegmentTimes(waypoints, 0.0, 0.0, timing);
    input.start_position = path.points_world.front();
    input.end_position = path.points_world.back();
    input.end_velocity = Eigen::Vector3d::Zero();
    input.end_acceleration = Eigen::Vector3d::Zero();
    problems.push_back({fmt::format("random seed={} M={} {}", seed, input.boxes.size(), "xyz"[axis]),
                        planning::buildAxisQp(input, options, axis), options.solver});
    return;
  }
}

// The fixed problem set, built once and shared by BM_QpOurs and BM_QpIpopt.
const std::vector<NamedQp>& fixedProblems() {
  static const std::vector<NamedQp> problems = [] {
    std::vector<NamedQp> list;
    addReplanQps(list);
    addRandomCorridorQp(list, 11, 0);
    addRandomCorridorQp(list, 12, 1);
    addRandomCorridorQp(list, 13, 2);
    return list;
  }();
  return problems;
}

constexpr int kFixedProblems = 6;

// Our solver on one problem; counters: its iterations and variables.
void timeOurs(benchmark::State& state, const NamedQp& qp) {
  const planning::qp::QpSolver solver(qp.solver);
  int iterations = 0;
  for (auto _ : state) {
    const planning::qp::QpResult result = solver.solve(qp.problem);
    if (!result.ok()) return state.SkipWithError(result.message.c_str());
    iterations = result.iterations;
    benchmark::DoNotOptimize(result);
  }
  state.SetLabel(qp.name);
  state.counters["iterations"] = iterations;
  state.counters["variables"] = static_cast<double>(qp.problem.variables());
}

void BM_QpOurs(benchmark::State& state) {
  const auto index = static_cast<std::size_t>(state.range(0));
  if (index >= fixedProblems().size()) return state.SkipWithError("problem could not be built");
  timeOurs(state, fixedProblems()[index]);
}

void BM_QpIpopt(benchmark::State& state) {
  const auto index = static_cast<std::size_t>(state.range(0));
  if (index >= fixedProblems().size()) return state.SkipWithError("problem could not be built");
  const NamedQp& qp = fixedProblems()[index];
  int iterations = 0;
  for (auto _ : state) {
    const test::IpoptQpResult result = test::solveWithIpopt(qp.problem);
    if (!result.ok()) return state.SkipWithError(result.message.c_str());
    iterations = result.iterations;
    benchmark::DoNotOptimize(result);
  }
  state.SetLabel(qp.name);
  state.counters["iterations"] = iterations;
}

// Both solvers on the same problem, alternating within each benchmark iteration, so that
// their ratio ("speedup", Ipopt's time over ours) is immune to the machine's load
// drifting between BM_QpOurs and BM_QpIpopt. The reported time is the pair's.
void BM_QpSpeedupOverIpopt(benchmark::State& state) {
  const auto index = static_cast<std::size_t>(state.range(0));
  if (index >= fixedProblems().size()) return state.SkipWithError("problem could not be built");
  const NamedQp& qp = fixedProblems()[index];
  const planning::qp::QpSolver solver(qp.solver);
  std::chrono::duration<double> ours{0.0};
  std::chrono::duration<double> ipopt{0.0};
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    const planning::qp::QpResult result = solver.solve(qp.problem);
    const auto middle = std::chrono::steady_clock::now();
    const test::IpoptQpResult reference = test::solveWithIpopt(qp.problem);
    ours += middle - start;
    ipopt += std::chrono::steady_clock::now() - middle;
    if (!result.ok() || !reference.ok()) return state.SkipWithError("a solver failed");
    benchmark::DoNotOptimize(result);
  }
  state.SetLabel(qp.name);
  state.counters["speedup"] = ipopt.count() / ours.count();
}

// M cubes of 1.0 m × 0.7 m × 1.0 m, each 0.8 m further along x and shifted alternately
// 0.3 m in y (a zig-zag), so that consecutive cubes overlap by 0.2 m in x and 0.4 m in y; 0.8 s per segment, from
// rest at the centre of the first cube to rest at the centre of the last, following a
// reference that moves along the chain at 1 m/s.
planning::BezierQpInput segmentChain(int segments, int degree) {
  planning::BezierQpInput input;
  for (int j = 0; j < segments; ++j) {
    const Eigen::Vector3d min(0.8 * j, j % 2 == 0 ? -0.5 : -0.2, 0.5);
    input.boxes.push_back({min, min + Eigen::Vector3d(1.0, 0.7, 1.0)});
    input.durations.push_back(0.8);
    Eigen::Matrix<double, 3, Eigen::Dynamic> reference(3, degree + 1);
    for (int i = 0; i <= degree; ++i) {
      reference.col(i) = Eigen::Vector3d(0.8 * (j + static_cast<double>(i) / degree) + 0.5, 0.0, 1.0);
    }
    input.reference.push_back(reference);
  }
  input.start_position = input.boxes.front().center();
  input.end_position = input.boxes.back().center();
  input.end_velocity = Eigen::Vector3d::Zero();
  input.end_acceleration = Eigen::Vector3d::Zero();
  return input;
}

// All three axis QPs of the chain, the work of one replan's QP stage.
template <typename Solve>
void runSegments(benchmark::State& state, Solve solve) {
  const planning::BezierQpOptions options;
  const planning::BezierQpInput input = segmentChain(static_cast<int>(state.range(0)), options.degree);
  std::vector<planning::qp::QpProblem> axes;
  for (int axis = 0; axis < 3; ++axis) axes.push_back(planning::buildAxisQp(input, options, axis));
  int iterations = 0;
  for (auto _ : state) {
    iterations = 0;
    for (const planning::qp::QpProblem& problem : axes) {
      const int used = solve(problem, options);
      if (used < 0) return state.SkipWithError("a chain QP was not solved");
      iterations += used;
    }
  }
  state.counters["iterations"] = iterations;  // summed over the three axes
  state.counters["variables"] = static_cast<double>(axes.front().variables());
}

void BM_QpSegments(benchmark::State& state) {
  runSegments(state, [](const planning::qp::QpProblem& problem, const planning::BezierQpOptions& options) {
    const planning::qp::QpResult result = planning::qp::QpSolver(options.solver).solve(problem);
    return result.ok() ? result.iterations : -1;
  });
}

void BM_QpSegmentsIpopt(benchmark::State& state) {
  runSegments(state, [](const planning::qp::QpProblem& problem, const planning::BezierQpOptions&) {
    const test::IpoptQpResult result = test::solveWithIpopt(problem);
    return result.ok() ? result.iterations : -1;
  });
}

// The committed dumps, sorted by file name: replan QPs of paper_obstacles, paper_open_room
// and obstacle_course_2ms at four times each, 8-54 variables.
const std::vector<NamedQp>& dumpedProblems() {
  static const std::vector<NamedQp> problems = [] {
    const std::filesystem::path folder = std::filesystem::path(QUADTRACK_SOURCE_DIR) / "tests/planning/data/qp_dumps";
    std::vector<std::filesystem::path> files;
    std::error_code ec;
    for (const auto& entry : std::filesystem::directory_iterator(folder, ec)) {
      if (entry.path().extension() == ".json") files.push_back(entry.path());
    }
    std::sort(files.begin(), files.end());
    std::vector<NamedQp> list;
    for (const std::filesystem::path& file : files) {
      planning::qp::QpProblem problem = planning::qp::readOsqpJsonFile(file.string());
      list.push_back({fmt::format("{} n={}", file.stem().string(), problem.variables()), std::move(problem), {}});
    }
    return list;
  }();
  return problems;
}

constexpr int kDumpedProblems = 36;

void BM_QpDumped(benchmark::State& state) {
  const auto index = static_cast<std::size_t>(state.range(0));
  if (index >= dumpedProblems().size()) return state.SkipWithError("the dump is missing");
  timeOurs(state, dumpedProblems()[index]);
}

BENCHMARK(BM_QpOurs)->DenseRange(0, kFixedProblems - 1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_QpIpopt)->DenseRange(0, kFixedProblems - 1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_QpSpeedupOverIpopt)->DenseRange(0, kFixedProblems - 1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_QpDumped)->DenseRange(0, kDumpedProblems - 1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_QpSegments)->RangeMultiplier(2)->Range(4, 64)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_QpSegmentsIpopt)->RangeMultiplier(2)->Range(4, 64)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
