// The target EKF (paper section III-A) at the tag camera's 30 Hz: one step (propagation to
// the next detection plus the gated correction of eq. 3) and a 3 s prediction at 0.1 s for
// the planner. Baseline measured in the same run: the CTRV mean propagation of eq. (2) alone.

#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "target/ctrv_model.hpp"
#include "target/target_ekf.hpp"
#include "target/target_predictor.hpp"

namespace {

using namespace quadtrack;

constexpr double kFrameRateHz = 30.0;
constexpr int kFramesPerTurn = 300;  // one turn per 10 s: the detections repeat every turn

int64_t frameTimeNs(int64_t k) { return std::llround(static_cast<double>(k) * 1e9 / kFrameRateHz); }

// Noisy detections of a UGV circling at 0.5 m/s, one turn long (the path is periodic).
std::vector<Eigen::Vector3d> circleDetections(const target::TargetEkfOptions& options) {
  std::mt19937 rng(42);
  std::normal_distribution<double> normal(0.0, 1.0);
  const double theta_dot = 2.0 * std::numbers::pi / (kFramesPerTurn / kFrameRateHz);
  const double radius_m = 0.5 / theta_dot;
  std::vector<Eigen::Vector3d> detections;
  for (int k = 0; k < kFramesPerTurn; ++k) {
    const double theta_rad = theta_dot * k / kFrameRateHz;
    detections.emplace_back(radius_m * std::sin(theta_rad) + options.sigma_px * normal(rng),
                            radius_m * (1.0 - std::cos(theta_rad)) + options.sigma_py * normal(rng),
                            theta_rad + options.sigma_theta * normal(rng));
  }
  return detections;
}

// A filter that has tracked the circle for one turn.
target::TargetEkf trackedFilter(const std::vector<Eigen::Vector3d>& detections) {
  target::TargetEkf ekf;
  for (int k = 0; k < kFramesPerTurn; ++k) ekf.update(frameTimeNs(k), detections[k]);
  return ekf;
}

void BM_CtrvPropagateMean(benchmark::State& state) {
  target::CtrvState x;
  x << 0.0, 0.0, 0.5, 0.1, 0.3;
  for (auto _ : state) {
    x = target::propagateCtrv(x, 1.0 / kFrameRateHz);
    benchmark::DoNotOptimize(x);
  }
}

void BM_EkfPropagateAndUpdate(benchmark::State& state) {
  const std::vector<Eigen::Vector3d> detections = circleDetections(target::TargetEkfOptions{});
  target::TargetEkf ekf = trackedFilter(detections);
  int64_t k = kFramesPerTurn;
  int64_t accepted = 0;
  for (auto _ : state) {
    const target::UpdateStatus status = ekf.update(frameTimeNs(k), detections[k % kFramesPerTurn]);
    accepted += status == target::UpdateStatus::kAccepted ? 1 : 0;
    ++k;
    benchmark::DoNotOptimize(ekf.state());
  }
  if (ekf.trackStatus() != target::TrackStatus::kTracking) state.SkipWithError("the filter lost the target");
  state.counters["accepted_fraction"] =
      static_cast<double>(accepted) / static_cast<double>(std::max<int64_t>(1, k - kFramesPerTurn));
}

void BM_PredictTarget(benchmark::State& state) {
  const target::TargetEkf ekf = trackedFilter(circleDetections(target::TargetEkfOptions{}));
  target::TargetPredictionOptions options;
  options.horizon_s = 3.0;
  options.dt_s = 0.1;
  options.model = state.range(0) == 0 ? target::MotionModel::kCtrv : target::MotionModel::kConstantVelocity;
  for (auto _ : state) {
    const target::TargetPrediction prediction = target::predictTarget(ekf, options);
    if (!prediction.ok()) {
      state.SkipWithError(prediction.message.c_str());
      return;
    }
    benchmark::DoNotOptimize(prediction);
  }
  state.SetLabel(target::toString(options.model));
}

BENCHMARK(BM_CtrvPropagateMean);
BENCHMARK(BM_EkfPropagateAndUpdate);
BENCHMARK(BM_PredictTarget)->DenseRange(0, 1)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
