// AprilTag detection time per image size and decimation: the recorded photographs (real
// clutter, several tags) scaled to 640×480 and 1280×720, and a rendered tag on a noise
// background at the same sizes; plus the pose of one detected tag.

#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <random>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "support/tag_image.hpp"
#include "target/tag_detector.hpp"
#include "target/tag_pose.hpp"

namespace {

using namespace quadtrack;

const cv::Size kSizes[] = {{640, 480}, {1280, 720}};

std::filesystem::path photograph() {
  const char* folder = std::getenv("QUADTRACK_DATA_DIR");
  const std::filesystem::path data = folder ? std::filesystem::path(folder)
                                            : std::filesystem::path(QUADTRACK_SOURCE_DIR) / ".." / "shared" / "data";
  return data / "apriltag" / "34085369442_304b6bafd9_c.jpg";
}

common::PinholeCamera cameraFor(const cv::Size& size) {
  common::PinholeCamera camera;
  camera.fx = camera.fy = 0.8 * size.width;
  camera.cx = 0.5 * (size.width - 1);
  camera.cy = 0.5 * (size.height - 1);
  return camera;
}

// A tag 1.5 m away, tilted, over blurred noise: texture the quad search must sift through
// (unblurred pixel noise would be a pathological worst case, no camera sees it).
cv::Mat renderedScene(const cv::Size& size) {
  test::TagScene scene;
  scene.width = size.width;
  scene.height = size.height;
  scene.tag_size = 0.218;
  scene.T_cam_tag.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d(1, 0.3, 0).normalized()).toRotationMatrix();
  scene.T_cam_tag.translation() = Eigen::Vector3d(0.1, 0.05, 1.5);
  cv::Mat image = test::renderTagImage(scene, cameraFor(size));
  cv::Mat noise(image.size(), CV_8UC1);
  cv::randu(noise, 0, 60);
  cv::GaussianBlur(noise, noise, cv::Size(0, 0), 2.0);
  cv::Mat background_mask = image == scene.background;
  cv::Mat noisy;
  cv::add(image, noise, noisy, background_mask);
  noisy.copyTo(image, background_mask);
  return image;
}

void runDetection(benchmark::State& state, const cv::Mat& image) {
  target::TagDetectorOptions options;
  options.decimate = static_cast<double>(state.range(1));
  const target::TagDetector detector(options);
  std::size_t found = 0;
  for (auto _ : state) {
    const target::TagDetectionResult result = detector.detect(image);
    found = result.detections.size();
    benchmark::DoNotOptimize(result);
  }
  state.counters["tags"] = static_cast<double>(found);
  state.SetLabel(std::to_string(image.cols) + "x" + std::to_string(image.rows));
}

void BM_DetectPhotograph(benchmark::State& state) {
  const cv::Mat original = cv::imread(photograph().string(), cv::IMREAD_GRAYSCALE);
  if (original.empty()) {
    state.SkipWithError("no recorded photograph (set QUADTRACK_DATA_DIR)");
    return;
  }
  cv::Mat image;
  cv::resize(original, image, kSizes[state.range(0)], 0, 0, cv::INTER_AREA);
  runDetection(state, image);
}

void BM_DetectRendered(benchmark::State& state) { runDetection(state, renderedScene(kSizes[state.range(0)])); }

void BM_TagPose(benchmark::State& state) {
  const cv::Size size = kSizes[0];
  target::TagDetectorOptions options;
  options.decimate = 1.0;
  const target::TagDetectionResult detected = target::TagDetector(options).detect(renderedScene(size));
  if (detected.detections.empty()) {
    state.SkipWithError("the rendered tag was not detected");
    return;
  }
  const common::PinholeCamera camera = cameraFor(size);
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        target::estimateTagPose(detected.detections.front().corners_px, camera, 0.218, target::TagPoseOptions{}));
  }
}

// Arguments: image size (0 = 640×480, 1 = 1280×720), decimation.
BENCHMARK(BM_DetectPhotograph)->ArgsProduct({{0, 1}, {1, 2, 4}})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_DetectRendered)->ArgsProduct({{0, 1}, {1, 2, 4}})->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TagPose)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
