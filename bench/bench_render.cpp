// Renderer frame times, 640 × 480: the forward stereo view of the paper_obstacles room (the
// VIO cameras; one frame and a stereo pair) with 1 and 2 threads, the downward view of the
// UGV with its tag (the detection camera), and the costs of the options (supersampling,
// motion blur, distortion, noise). Report medians: run with --benchmark_repetitions=N.

#include <benchmark/benchmark.h>

#include <cmath>

#include "sim/renderer.hpp"

namespace {

using namespace quadtrack;

/// scenarios/paper_obstacles.yaml: the room, the wall with its hole, the pillar.
sim::RenderWorld paperObstaclesWorld() {
  sim::RenderWorld world;
  world.bounds = {Eigen::Vector3d(-1.0, -3.5, 0.0), Eigen::Vector3d(10.0, 3.5, 2.5)};
  world.obstacles = {{Eigen::Vector3d(4.0, -2.0, 0.0), Eigen::Vector3d(4.3, -0.5, 2.5)},
                     {Eigen::Vector3d(4.0, 0.5, 0.0), Eigen::Vector3d(4.3, 2.0, 2.5)},
                     {Eigen::Vector3d(4.0, -0.5, 0.35), Eigen::Vector3d(4.3, 0.5, 2.5)},
                     {Eigen::Vector3d(6.6, 0.9, 0.0), Eigen::Vector3d(7.1, 1.4, 2.5)}};
  return world;
}

/// 640 × 480, f = 450 px, with EuRoC-like distortion when `distorted`.
sim::CameraSpec camera640(bool distorted) {
  sim::CameraSpec camera;
  camera.intrinsics.fx = camera.intrinsics.fy = 450.0;
  camera.intrinsics.cx = 319.5;
  camera.intrinsics.cy = 239.5;
  if (distorted) camera.intrinsics.k1 = -0.28, camera.intrinsics.k2 = 0.074;
  return camera;
}

/// The UAV's forward camera at the scenario start, pitched 10° down, seen towards the wall.
Eigen::Isometry3d forwardCamera() {
  Eigen::Isometry3d T_world_cam = Eigen::Isometry3d::Identity();
  // Optical z forward = world x, x right = world −y, y down = world −z; then pitch down.
  T_world_cam.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  T_world_cam.linear() = T_world_cam.linear() * Eigen::AngleAxisd(-0.17, Eigen::Vector3d::UnitX()).toRotationMatrix();
  T_world_cam.translation() = Eigen::Vector3d(0.1, 0.0, 0.8);
  return T_world_cam;
}

/// The UGV at its first waypoint.
Eigen::Isometry3d ugvPose() {
  Eigen::Isometry3d T_world_ugv = Eigen::Isometry3d::Identity();
  T_world_ugv.translation() = Eigen::Vector3d(1.5, 0.5, 0.0);
  return T_world_ugv;
}
/// The detection camera 0.8 m above the UGV's tag, looking straight down.
Eigen::Isometry3d downwardCamera() {
  Eigen::Isometry3d T_world_cam = Eigen::Isometry3d::Identity();
  T_world_cam.linear() << 0, -1, 0, -1, 0, 0, 0, 0, -1;  // z down, x = −y_world, y = −x_world
  T_world_cam.translation() = Eigen::Vector3d(1.5, 0.5, 1.0);
  return T_world_cam;
}

/// Options for `threads` threads and everything else at its default.
sim::RenderOptions optionsWith(int threads) {
  sim::RenderOptions options;
  options.threads = threads;
  return options;
}

/// Frames per second in the report (the stereo pair renders two per iteration).
void reportFrames(benchmark::State& state, int frames_per_iteration) {
  state.SetItemsProcessed(state.iterations() * frames_per_iteration);
}

// One forward frame; arg: threads.
void BM_ForwardFrame(benchmark::State& state) {
  const sim::Renderer renderer(paperObstaclesWorld(), camera640(false), optionsWith(static_cast<int>(state.range(0))));
  std::uint64_t frame = 0;
  for (auto _ : state) benchmark::DoNotOptimize(renderer.render(ugvPose(), forwardCamera(), frame++));
  reportFrames(state, 1);
}
BENCHMARK(BM_ForwardFrame)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// The stereo pair, 0.11 m apart (two frames); arg: threads.
void BM_ForwardStereoPair(benchmark::State& state) {
  const sim::Renderer renderer(paperObstaclesWorld(), camera640(false), optionsWith(static_cast<int>(state.range(0))));
  const Eigen::Isometry3d T_world_left = forwardCamera();
  const Eigen::Isometry3d T_world_right = T_world_left * Eigen::Translation3d(0.11, 0.0, 0.0);
  std::uint64_t frame = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(renderer.render(ugvPose(), T_world_left, frame));
    benchmark::DoNotOptimize(renderer.render(ugvPose(), T_world_right, frame++));
  }
  reportFrames(state, 2);
}
BENCHMARK(BM_ForwardStereoPair)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// The downward detection view with the tag; arg: threads.
void BM_DownwardTagFrame(benchmark::State& state) {
  const sim::Renderer renderer(paperObstaclesWorld(), camera640(false), optionsWith(static_cast<int>(state.range(0))));
  std::uint64_t frame = 0;
  for (auto _ : state) benchmark::DoNotOptimize(renderer.render(ugvPose(), downwardCamera(), frame++));
  reportFrames(state, 1);
}
BENCHMARK(BM_DownwardTagFrame)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

// Forward frame, 2 threads, with one option changed: 0 distortion (table-driven rays),
// 1 supersampling 2, 2 motion blur 4 poses, 3 no noise, 4 with depth and id buffers.
void BM_ForwardFrameVariant(benchmark::State& state) {
  const int variant = static_cast<int>(state.range(0));
  sim::RenderOptions options = optionsWith(2);
  if (variant == 1) options.supersampling = 2;
  if (variant == 2) options.motion_blur_samples = 4;
  if (variant == 3) options.noise_sigma = 0.0;
  const sim::Renderer renderer(paperObstaclesWorld(), camera640(variant == 0), options);
  const Eigen::Isometry3d T_world_cam = forwardCamera();
  const Eigen::Isometry3d T_world_cam_close = T_world_cam * Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitY());
  std::uint64_t frame = 0;
  for (auto _ : state) {
    if (variant == 2) {
      benchmark::DoNotOptimize(renderer.renderBlurred(ugvPose(), T_world_cam, T_world_cam_close, frame++));
    } else if (variant == 4) {
      benchmark::DoNotOptimize(renderer.renderWithDepth(ugvPose(), T_world_cam, frame++));
    } else {
      benchmark::DoNotOptimize(renderer.render(ugvPose(), T_world_cam, frame++));
    }
  }
  reportFrames(state, 1);
}
BENCHMARK(BM_ForwardFrameVariant)->DenseRange(0, 4)->Unit(benchmark::kMillisecond)->UseRealTime();

// A frame as the loop's cameras take it: exposed for 4 ms while the UAV moves at 1 m/s and
// turns at 0.5 rad/s, blurred in image space (the rig's model); args: 0 the forward view, 1
// the downward tag view (nearer surfaces, so more blur per pixel); threads (1 times the
// work alone, steadier on a shared machine; 2 as the loop renders).
void BM_ExposedFrame(benchmark::State& state) {
  sim::RenderOptions options = optionsWith(static_cast<int>(state.range(1)));
  options.motion_blur_model = sim::MotionBlurModel::kImageSpace;
  options.motion_blur_samples = 16;
  const sim::Renderer renderer(paperObstaclesWorld(), camera640(false), options);
  const Eigen::Isometry3d T_world_cam = state.range(0) == 0 ? forwardCamera() : downwardCamera();
  constexpr double kExposure_s = 0.004;
  const Eigen::Isometry3d T_world_cam_close = Eigen::Translation3d(kExposure_s * Eigen::Vector3d(1.0, 0.0, 0.0)) *
                                              T_world_cam * Eigen::AngleAxisd(kExposure_s * 0.5, Eigen::Vector3d::UnitY());
  std::uint64_t frame = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(renderer.renderExposure(ugvPose(), T_world_cam, T_world_cam_close, 1.0, frame++));
  }
  reportFrames(state, 1);
}
BENCHMARK(BM_ExposedFrame)->ArgsProduct({{0, 1}, {1, 2}})->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
