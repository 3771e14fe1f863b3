#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <opencv2/imgcodecs.hpp>

#include "support/recorded_data.hpp"
#include "scenario/scenario.hpp"
#include "support/camera_fixtures.hpp"
#include "support/tag_image.hpp"
#include "target/tag_detector.hpp"
#include "target/tag_pose.hpp"

namespace quadtrack::target {
namespace {

struct ReferenceDetection {
  int id = -1;
  std::array<Eigen::Vector2d, 4> corners_px;
};

// Lines "id, (x y), (x y), (x y), (x y)" as written by apriltag's own detection test.
std::vector<ReferenceDetection> readReference(const std::filesystem::path& file) {
  std::vector<ReferenceDetection> references;
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    ReferenceDetection r;
    double p[8];
    const int parsed = std::sscanf(line.c_str(), "%d, (%lf %lf), (%lf %lf), (%lf %lf), (%lf %lf)", &r.id, &p[0], &p[1],
                                   &p[2], &p[3], &p[4], &p[5], &p[6], &p[7]);
    if (parsed != 9) throw std::runtime_error("bad reference line in " + file.string() + ": " + line);
    for (std::size_t k = 0; k < 4; ++k) r.corners_px[k] = Eigen::Vector2d(p[2 * k], p[2 * k + 1]);
    references.push_back(r);
  }
  return references;
}

double maxCornerDistance(const std::array<Eigen::Vector2d, 4>& a, const std::array<Eigen::Vector2d, 4>& b) {
  double worst = 0.0;
  for (std::size_t k = 0; k < 4; ++k) worst = std::max(worst, (a[k] - b[k]).cwiseAbs().maxCoeff());
  return worst;
}

// Upstream's test: tag36h11, quad_decimate 1, refine_edges off, the other settings default.
// The reference files hold apriltag's raw corners (pixel centres at +0.5), so ours are
// compared after adding kApriltagPixelOffset back.
//
// Upstream decodes the JPEGs with its own decoder (pjpeg), which Debian's libapriltag does
// not export; we decode with OpenCV (libjpeg-turbo), whose IDCT differs by about ±1 grey
// level. Adding ±1 uniform grey noise to these photographs moves the worst-conditioned
// corners by 0.3-0.6 px (measured), so a 0.1 px bound cannot hold for every corner of
// every tag. What must hold: the same tags, one for one, every corner within 0.25 px, and
// at least 90 % of the tags with every corner within upstream's 0.1 px (measured: 44 of 47,
// worst 0.139 px).
TEST(TagDetector, RealPhotographsMatchUpstreamReference) {
  const std::filesystem::path folder = test::recordedDataFolder() / "apriltag";
  if (!std::filesystem::is_directory(folder)) GTEST_SKIP() << "no recorded data at " << folder << " (set QUADTRACK_DATA_DIR)";
  TagDetectorOptions options;
  options.decimate = 1.0;
  options.refine_edges = false;
  const TagDetector detector(options);
  int images = 0;
  int references_total = 0;
  int within_upstream_tolerance = 0;
  for (const auto& entry : std::filesystem::directory_iterator(folder)) {
    if (entry.path().extension() != ".jpg") continue;
    ++images;
    const cv::Mat image = cv::imread(entry.path().string(), cv::IMREAD_GRAYSCALE);
    ASSERT_FALSE(image.empty()) << entry.path();
    const std::vector<ReferenceDetection> references = readReference(std::filesystem::path(entry.path()).replace_extension(".txt"));
    const TagDetectionResult result = detector.detect(image);
    ASSERT_TRUE(result.ok) << result.message;
    EXPECT_EQ(result.detections.size(), references.size()) << entry.path();
    std::vector<bool> used(result.detections.size(), false);
    for (const ReferenceDetection& reference : references) {
      ++references_total;
      double best = INFINITY;
      std::size_t best_index = 0;
      for (std::size_t d = 0; d < result.detections.size(); ++d) {
        if (used[d] || result.detections[d].id != reference.id) continue;
        std::array<Eigen::Vector2d, 4> raw = result.detections[d].corners_px;
        for (Eigen::Vector2d& corner : raw) corner += Eigen::Vector2d::Constant(kApriltagPixelOffset);
        const double distance = maxCornerDistance(raw, reference.corners_px);
        if (distance < best) best = distance, best_index = d;
      }
      EXPECT_LE(best, 0.25) << entry.path().filename() << ": reference tag " << reference.id << " at ("
                            << reference.corners_px[0].transpose() << ")";
      if (best <= 0.25) used[best_index] = true;
      if (best <= 0.1) ++within_upstream_tolerance;
    }
  }
  EXPECT_EQ(images, 3);
  EXPECT_GE(within_upstream_tolerance, 0.9 * references_total) << within_upstream_tolerance << " of " << references_total;
  RecordProperty("within_0_1_px", std::to_string(within_upstream_tolerance) + " of " + std::to_string(references_total));
}

common::PinholeCamera testCamera() {
  common::PinholeCamera camera;
  camera.fx = 520.0;
  camera.fy = 518.0;
  camera.cx = 319.5;
  camera.cy = 241.0;
  return camera;
}

// Rendered tags: the id is decoded and the corners land where the camera projects the
// tag's true corners. On such ideal images apriltag's corners scatter by about 0.15 px RMS
// (its line fits run over gradient clusters quantised to pixels; measured 0.14-0.15 px with
// 4 or 8 samples per pixel side), so the bounds are 0.2 px RMS and 0.4 px per corner. The
// mean error checks the pixel convention: without kApriltagPixelOffset it would be +0.5 px.
TEST(TagDetector, RenderedTagCornersMatchTheProjection) {
  const common::PinholeCamera camera = testCamera();
  TagDetectorOptions options;
  options.decimate = 1.0;
  const TagDetector detector(options);
  const std::vector<Eigen::Isometry3d> poses = {
      test::poseAt(Eigen::Vector3d(0.0, 0.0, 1.0), Eigen::Vector3d::Zero()),
      test::poseAt(Eigen::Vector3d(0.013, 0.007, 1.0), Eigen::Vector3d::Zero()),
      test::poseAt(Eigen::Vector3d(0.1, -0.05, 1.2), Eigen::Vector3d(0.0, 0.0, 0.7)),
      test::poseAt(Eigen::Vector3d(-0.2, 0.1, 1.5), Eigen::Vector3d(0.5, 0.2, -2.0)),
      test::poseAt(Eigen::Vector3d(0.05, 0.2, 0.9), Eigen::Vector3d(-0.4, 0.5, 3.0)),
      test::poseAt(Eigen::Vector3d(0.0, 0.0, 2.5), Eigen::Vector3d(0.2, 0.1, 1.0)),
  };
  Eigen::Vector2d error_sum = Eigen::Vector2d::Zero();
  double squared_sum = 0.0;
  int corners = 0;
  for (std::size_t p = 0; p < poses.size(); ++p) {
    test::TagScene scene;
    scene.id = 17 + static_cast<int>(p);
    scene.T_cam_tag = poses[p];
    const TagDetectionResult result = detector.detect(test::renderTagImage(scene, camera));
    ASSERT_TRUE(result.ok) << result.message;
    ASSERT_EQ(result.detections.size(), 1u) << "pose " << p;
    const TagDetection& detection = result.detections.front();
    EXPECT_EQ(detection.id, scene.id);
    EXPECT_EQ(detection.hamming, 0);
    const std::array<Eigen::Vector3d, 4> corners_tag = tagCorners(scene.tag_size);
    for (std::size_t k = 0; k < 4; ++k) {
      const Eigen::Vector2d error = detection.corners_px[k] - *camera.project(poses[p] * corners_tag[k]);
      EXPECT_LT(error.norm(), 0.4) << "pose " << p << " corner " << k << ": error " << error.transpose();
      error_sum += error;
      squared_sum += error.squaredNorm();
      ++corners;
    }
  }
  EXPECT_LT(std::sqrt(squared_sum / corners), 0.2);
  EXPECT_LT((error_sum / corners).cwiseAbs().maxCoeff(), 0.05) << (error_sum / corners).transpose();
}

TEST(TagDetector, DecimationAndThreadsStillFindTheTag) {
  const common::PinholeCamera camera = testCamera();
  test::TagScene scene;
  scene.id = 5;
  scene.T_cam_tag = test::poseAt(Eigen::Vector3d(0.1, 0.0, 1.3), Eigen::Vector3d(0.3, 0.0, 0.4));
  const cv::Mat image = test::renderTagImage(scene, camera);
  for (const double decimate : {1.0, 2.0, 3.0}) {
    for (const int threads : {1, 2}) {
      TagDetectorOptions options;
      options.decimate = decimate;
      options.threads = threads;
      const TagDetectionResult result = TagDetector(options).detect(image);
      ASSERT_TRUE(result.ok);
      ASSERT_EQ(result.detections.size(), 1u) << "decimate " << decimate << " threads " << threads;
      EXPECT_EQ(result.detections.front().id, 5);
    }
  }
}

TEST(TagDetector, NoTagAndBadImages) {
  const TagDetector detector(TagDetectorOptions{});
  const TagDetectionResult blank = detector.detect(cv::Mat(480, 640, CV_8UC1, cv::Scalar(128)));
  EXPECT_TRUE(blank.ok);
  EXPECT_TRUE(blank.detections.empty());
  EXPECT_TRUE(detector.detect(cv::Mat(480, 640, CV_8UC3, cv::Scalar(10, 20, 30))).ok);
  EXPECT_FALSE(detector.detect(cv::Mat()).ok);
  const TagDetectionResult wide = detector.detect(cv::Mat(10, 10, CV_16UC1, cv::Scalar(0)));
  EXPECT_FALSE(wide.ok);
  EXPECT_NE(wide.message.find("8-bit"), std::string::npos);
}

TEST(TagDetector, OptionsAreValidated) {
  std::string error;
  TagDetectorOptions unknown;
  unknown.family = "tag99h1";
  EXPECT_FALSE(unknown.isValid(&error));
  EXPECT_NE(error.find("tag99h1"), std::string::npos);
  EXPECT_NE(error.find("tag36h11"), std::string::npos);  // the message lists the known ones
  EXPECT_THROW(TagDetector{unknown}, std::invalid_argument);
  TagDetectorOptions decimate;
  decimate.decimate = 0.5;
  EXPECT_FALSE(decimate.isValid(&error));
  TagDetectorOptions hamming;
  hamming.max_hamming = 3;
  EXPECT_FALSE(hamming.isValid(&error));
  TagDetectorOptions threads;
  threads.threads = 0;
  EXPECT_FALSE(threads.isValid(&error));
}

// The scenario validates tag ids against hard-coded family sizes; they must be the library's.
TEST(TagDetector, ScenarioFamilySizesAreTheLibrarys) {
  for (const std::string& family : tagFamilyNames()) {
    TagDetectorOptions options;
    options.family = family;
    options.max_hamming = 0;  // the correction tables are not needed to count codes
    const TagDetector detector(options);
    const std::optional<int> scenario_size = scenario::tagFamilySize(family);
    ASSERT_TRUE(scenario_size.has_value()) << family;
    EXPECT_EQ(*scenario_size, detector.familySize()) << family;
  }
}

TEST(TagDetector, MovedDetectorStillWorks) {
  TagDetector first(TagDetectorOptions{});
  TagDetector second = std::move(first);
  test::TagScene scene;
  scene.T_cam_tag = test::poseAt(Eigen::Vector3d(0.0, 0.0, 1.0), Eigen::Vector3d::Zero());
  const TagDetectionResult result = second.detect(test::renderTagImage(scene, testCamera()));
  ASSERT_TRUE(result.ok);
  EXPECT_EQ(result.detections.size(), 1u);
}

}  // namespace
}  // namespace quadtrack::target
