// The VIO's time per stereo frame, front end (feature tracking) plus back end (sliding-window
// solve, marginalization), over a rendered 20 s excitation flight of paper_open_room at up to
// 1.5 m/s (640 × 480 stereo at 30 Hz, 200 Hz IMU). Images are decoded outside the timers.
// Budget: a mean of 15 ms per frame on this 2-core machine. Counters: mean, p50 and p99 of the
// total, and the means of the two ends, in ms; ATE as a check that the timed run is a good one.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "apps/render_command.hpp"
#include "vio/euroc_dataset.hpp"
#include "vio/stereo_inertial_odometry.hpp"
#include "vio/trajectory_evaluation.hpp"

namespace {

using namespace quadtrack;

double percentile(std::vector<double> values, double p) {
  std::sort(values.begin(), values.end());
  const auto rank = static_cast<std::size_t>(std::ceil(p / 100.0 * static_cast<double>(values.size())));
  return values[std::clamp<std::size_t>(rank, 1, values.size()) - 1];
}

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
  std::vector<double> total_ms, front_ms, back_ms;
  std::vector<vio::StampedPose> trajectory;
  for (auto _ : state) {
    total_ms.clear(), front_ms.clear(), back_ms.clear(), trajectory.clear();
    const vio::VioRun run = vio::runVio(dataset, vio::VioOptions{}, [&](const vio::VioFrameResult& frame) {
      front_ms.push_back(frame.front_end_ms);
      back_ms.push_back(frame.back_end_ms);
      total_ms.push_back(frame.front_end_ms + frame.back_end_ms);
      if (frame.estimate.status == vio::EstimatorStatus::kTracking) {
        trajectory.push_back({frame.estimate.t_ns, frame.estimate.state.p_world_body, frame.estimate.state.q_world_body});
      }
    });
    state.counters["resets"] = run.resets;
  }
  const auto mean = [](const std::vector<double>& v) {
    double sum = 0.0;
    for (double x : v) sum += x;
    return sum / static_cast<double>(v.size());
  };
  std::vector<vio::StampedPose> truth;
  for (const vio::GroundTruthState& s : dataset.ground_truth) truth.push_back({s.t_ns, s.p_world_body, s.q_world_body});
  const vio::TrajectoryEvaluation evaluation = vio::evaluateTrajectory(trajectory, truth);
  state.counters["frame_mean_ms"] = mean(total_ms);
  state.counters["frame_p50_ms"] = percentile(total_ms, 50);
  state.counters["frame_p99_ms"] = percentile(total_ms, 99);
  state.counters["front_mean_ms"] = mean(front_ms);
  state.counters["back_mean_ms"] = mean(back_ms);
  state.counters["ate_cm"] = 100.0 * evaluation.ate_rmse_m;
}
BENCHMARK(BM_VioPerStereoFrame)->Unit(benchmark::kMillisecond)->Iterations(1)->Repetitions(3);

}  // namespace
BENCHMARK_MAIN();
