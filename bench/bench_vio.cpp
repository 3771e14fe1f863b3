// The VIO's time per stereo frame, front end (feature tracking) plus back end (sliding-window
// solve, marginalization), over a rendered 20 s excitation flight of paper_open_room at up to
// 1.5 m/s (640 × 480 stereo at 30 Hz, 200 Hz IMU). Images are decoded outside the timers.
// Budget: a mean of 15 ms per frame on this 2-core machine. Counters: mean, p50 and p99 of the
// total, and the means of the two ends, in ms; ATE as a check that the timed run is a good one.

#include <benchmark/benchmark.h>

#include <filesystem>

#include "apps/render_command.hpp"
#include "vio/euroc_dataset.hpp"
#include "vio/stereo_inertial_odometry.hpp"
#include "vio/trajectory_evaluation.hpp"

namespace {

using namespace quadtrack;

// Renders the flight once per process.
const vio::EurocDataset& flight() {
  static const vio::EurocDataset dataset = [] {
    const std::filesystem::path folder = std::filesystem::temp_directory_path() / "quadtrack_bench_vio_flight";
    std::filesystem::remove_all(folder);
    apps::RenderCommandOptions render;
    render.scenario = "paper_open_room";
    render.out_folder = folder.string();
    render.duration = 20.0;
    apps::runRenderCommand(render);
    return vio::readEurocDataset(folder);
  }();
  return dataset;
}

void BM_VioPerStereoFrame(benchmark::State& state) {
  const vio::EurocDataset& dataset = flight();
  vio::VioRun run;
  for (auto _ : state) run = vio::runVio(dataset, vio::VioOptions{});
  const vio::VioTimings timings = vio::summarizeTimings(run);
  const vio::TrajectoryEvaluation evaluation =
      vio::evaluateTrajectory(vio::estimatedTrajectory(run), vio::groundTruthTrajectory(dataset));
  state.counters["resets"] = run.resets;
  state.counters["frame_mean_ms"] = timings.mean_ms;
  state.counters["frame_p50_ms"] = timings.p50_ms;
  state.counters["frame_p99_ms"] = timings.p99_ms;
  state.counters["front_mean_ms"] = timings.front_end_mean_ms;
  state.counters["back_mean_ms"] = timings.back_end_mean_ms;
  state.counters["ate_cm"] = 100.0 * evaluation.ate_rmse_m;
}
BENCHMARK(BM_VioPerStereoFrame)->Unit(benchmark::kMillisecond)->Iterations(1)->Repetitions(3);

}  // namespace
BENCHMARK_MAIN();
