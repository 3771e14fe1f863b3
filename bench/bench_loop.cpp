// The whole closed loop per simulated second, broken down by stage: paper_obstacles for 10 s
// with the rendered tag, once flying on the VIO (the full system, `make demo`'s) and once on
// the truth (the baseline in the same run: the cost of the VIO is the difference). Counters
// are wall-clock ms per simulated second (1000 is real time on one core); the VIO's front and
// back end run on its worker thread, beside the loop's own stages, and vio_wait is how long
// the loop waited for them. rtf is the real-time factor of the run.

#include <benchmark/benchmark.h>

#include <chrono>

#include "scenario/scenario.hpp"
#include "system/tracking_loop.hpp"

namespace {

using namespace quadtrack;

constexpr double kSimulated_s = 10.0;

void BM_LoopPerSimulatedSecond(benchmark::State& state) {
  const scenario::Scenario scenario = scenario::loadBuiltinScenario("paper_obstacles");
  system::TrackingLoopOptions options;
  options.duration_s = kSimulated_s;
  options.odometry = state.range(0) == 1 ? system::OdometrySource::kVio : system::OdometrySource::kTruth;
  options.render_threads = static_cast<int>(state.range(1));
  system::LoopOutcome outcome;
  double wall_s = 0.0;
  for (auto _ : state) {
    const auto start = std::chrono::steady_clock::now();
    outcome = system::runTrackingLoop(scenario, options, {});
    wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  const double per_s = 1.0 / outcome.sim_time_s;
  const system::StageTimes& t = outcome.stages;
  state.counters["rtf"] = outcome.sim_time_s / wall_s;
  state.counters["render_tag_ms"] = t.render_tag_camera_ms * per_s;
  state.counters["detect_tag_ms"] = t.detect_tag_ms * per_s;
  state.counters["render_stereo_ms"] = t.render_stereo_ms * per_s;
  state.counters["vio_wait_ms"] = t.vio_wait_ms * per_s;
  state.counters["planning_ms"] = t.planning_ms * per_s;
  state.counters["control_ms"] = t.control_ms * per_s;
  state.counters["dynamics_ms"] = t.dynamics_ms * per_s;
  if (outcome.vio) {
    state.counters["vio_front_ms"] = outcome.vio->front_end_total_ms * per_s;
    state.counters["vio_back_ms"] = outcome.vio->back_end_total_ms * per_s;
  }
}
// Arguments: odometry (1 VIO, 0 truth), rendering threads (2, the command line's default).
BENCHMARK(BM_LoopPerSimulatedSecond)
    ->ArgsProduct({{1, 0}, {2}})
    ->ArgNames({"vio", "render_threads"})
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->Repetitions(3);

}  // namespace
BENCHMARK_MAIN();
