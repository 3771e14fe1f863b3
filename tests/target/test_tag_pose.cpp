#include <gtest/gtest.h>

#include <random>

#include "support/camera_fixtures.hpp"
#include "support/tag_image.hpp"
#include "target/tag_detector.hpp"
#include "target/tag_measurement.hpp"
#include "target/tag_pose.hpp"

namespace quadtrack::target {
namespace {

std::array<Eigen::Vector2d, 4> projectCorners(const Eigen::Isometry3d& T_cam_tag, double size,
                                              const common::PinholeCamera& camera) {
  const std::array<Eigen::Vector3d, 4> corners = tagCorners(size);
  std::array<Eigen::Vector2d, 4> pixels;
  for (std::size_t k = 0; k < 4; ++k) pixels[k] = *camera.project(T_cam_tag * corners[k]);
  return pixels;
}

double rotationAngle(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

TEST(TagPose, ExactCornersGiveTheExactPose) {
  const common::PinholeCamera camera = test::euRocCam0();
  const TagPoseOptions options;
  for (const Eigen::Isometry3d& truth :
       {test::poseAt(Eigen::Vector3d(0.1, -0.1, 1.0), Eigen::Vector3d(0.4, -0.3, 0.2)),
        test::poseAt(Eigen::Vector3d(-0.6, 0.3, 2.0), Eigen::Vector3d(-0.7, 0.1, 2.5)),
        test::poseAt(Eigen::Vector3d(0.4, 0.35, 0.7), Eigen::Vector3d(0.2, 0.9, -1.0))}) {
    const TagPose pose = estimateTagPose(projectCorners(truth, 0.218, camera), camera, 0.218, options);
    ASSERT_TRUE(pose.ok()) << toString(pose.status) << ": " << pose.message;
    // Exact data: only the undistortion (1e-12) and IPPE's arithmetic limit the accuracy.
    EXPECT_LT((pose.T_cam_tag.translation() - truth.translation()).norm(), 1e-8);
    EXPECT_LT(rotationAngle(pose.T_cam_tag.linear(), truth.linear()), 1e-8);
    EXPECT_LT(pose.reprojection_error_px, 1e-6);
  }
}

// A small fronto-parallel tag with corner noise: IPPE's two solutions fit equally well.
// Without a prior that is reported as ambiguous; with the true normal as prior the right
// one is chosen.
TEST(TagPose, AmbiguityIsReportedOrResolvedByTheNormalPrior) {
  const common::PinholeCamera camera = test::euRocCam0();
  const Eigen::Isometry3d truth = test::poseAt(Eigen::Vector3d(0.0, 0.0, 4.0), Eigen::Vector3d(0.08, 0.0, 0.3));
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.3);
  int ambiguous = 0;
  int resolved = 0;
  constexpr int kTrials = 50;
  for (int trial = 0; trial < kTrials; ++trial) {
    std::array<Eigen::Vector2d, 4> corners = projectCorners(truth, 0.2, camera);
    for (Eigen::Vector2d& c : corners) c += Eigen::Vector2d(noise(rng), noise(rng));
    const TagPose free = estimateTagPose(corners, camera, 0.2, TagPoseOptions{});
    ambiguous += free.status == TagPoseStatus::kAmbiguous ? 1 : 0;
    const TagPose prior = estimateTagPose(corners, camera, 0.2, TagPoseOptions{}, truth.linear().col(2));
    if (!prior.ok()) continue;
    // IPPE's other solution mirrors the normal about the line of sight: the chosen normal
    // must be nearer the true one than that mirror image.
    const Eigen::Vector3d n_true = truth.linear().col(2);
    const Eigen::Vector3d sight = truth.translation().normalized();
    const Eigen::Vector3d n_mirror = 2.0 * n_true.dot(sight) * sight - n_true;
    const Eigen::Vector3d n_chosen = prior.T_cam_tag.linear().col(2);
    if ((n_chosen - n_true).norm() < (n_chosen - n_mirror).norm()) ++resolved;
  }
  EXPECT_GT(ambiguous, kTrials / 2);
  EXPECT_GT(resolved, kTrials * 9 / 10);
}

TEST(TagPose, ImplausiblePosesAreRejected) {
  const common::PinholeCamera camera = test::euRocCam0();
  const Eigen::Isometry3d truth = test::poseAt(Eigen::Vector3d(0.1, 0.0, 1.5), Eigen::Vector3d(0.5, 0.2, 0.1));
  const std::array<Eigen::Vector2d, 4> corners = projectCorners(truth, 0.2, camera);
  TagPoseOptions near;
  near.max_distance = 1.0;
  EXPECT_EQ(estimateTagPose(corners, camera, 0.2, near).status, TagPoseStatus::kTooFar);
  std::array<Eigen::Vector2d, 4> skewed = corners;
  skewed[2] += Eigen::Vector2d(12.0, -9.0);  // no square projects like this
  EXPECT_EQ(estimateTagPose(skewed, camera, 0.2, TagPoseOptions{}).status, TagPoseStatus::kReprojectionError);
  // A prior pointing the other way matches neither solution.
  EXPECT_EQ(estimateTagPose(corners, camera, 0.2, TagPoseOptions{}, -truth.linear().col(2)).status,
            TagPoseStatus::kNormalMismatch);
  std::array<Eigen::Vector2d, 4> broken = corners;
  broken[1].x() = NAN;
  EXPECT_EQ(estimateTagPose(broken, camera, 0.2, TagPoseOptions{}).status, TagPoseStatus::kInvalidInput);
  EXPECT_EQ(estimateTagPose(corners, camera, 0.0, TagPoseOptions{}).status, TagPoseStatus::kInvalidInput);
  common::PinholeCamera no_focal = camera;
  no_focal.fx = 0.0;
  EXPECT_EQ(estimateTagPose(corners, no_focal, 0.2, TagPoseOptions{}).status, TagPoseStatus::kInvalidInput);
}

// Image to pose through the detector, on a distorted rendering: corner errors of ~0.1 px
// at 1.2 m with f ≈ 458 px move the tag by about 1.2 · 0.1 / 458 ≈ 0.3 mm laterally and,
// through the tag's apparent size (0.2 m ≈ 76 px), ~1.2 m · 0.1 / 76 ≈ 2 mm in depth.
TEST(TagPose, FromARenderedDistortedImage) {
  const common::PinholeCamera camera = test::euRocCam0();
  test::TagScene scene;
  scene.width = 752;
  scene.height = 480;
  scene.id = 42;
  scene.T_cam_tag = test::poseAt(Eigen::Vector3d(0.15, -0.05, 1.2), Eigen::Vector3d(0.35, -0.2, 1.1));
  TagDetectorOptions detector_options;
  detector_options.decimate = 1.0;
  const TagDetectionResult detected = TagDetector(detector_options).detect(test::renderTagImage(scene, camera));
  ASSERT_TRUE(detected.ok);
  ASSERT_EQ(detected.detections.size(), 1u);
  const TagPose pose = estimateTagPose(detected.detections.front().corners_px, camera, scene.tag_size, TagPoseOptions{});
  ASSERT_TRUE(pose.ok()) << toString(pose.status) << ": " << pose.message;
  EXPECT_LT((pose.T_cam_tag.translation() - scene.T_cam_tag.translation()).norm(), 0.005);
  EXPECT_LT(rotationAngle(pose.T_cam_tag.linear(), scene.T_cam_tag.linear()), 0.02);
  EXPECT_LT(pose.reprojection_error_px, 0.3);
}

// The whole chain of the tracker: a downward camera on the UAV 0.8 m above the tag, the
// rendered image, detection, the pose resolved with the flat-tag prior, and z of eq. (3).
// Corner noise ~0.15 px at 0.8 m with f = 458 px gives ~0.3 mm laterally; the heading
// comes from the tag's edges (~70 px long): ~0.15/70 ≈ 2 mrad.
TEST(TagPose, ImageToMeasurementOfEq3) {
  const common::PinholeCamera camera = test::euRocCam0();
  Eigen::Matrix3d R_body_cam;  // optical z = -body z (down), optical x = -body y
  R_body_cam.col(0) = -Eigen::Vector3d::UnitY();
  R_body_cam.col(1) = -Eigen::Vector3d::UnitX();
  R_body_cam.col(2) = -Eigen::Vector3d::UnitZ();
  Eigen::Isometry3d T_body_cam = Eigen::Isometry3d::Identity();
  T_body_cam.linear() = R_body_cam;
  const TagMeasurementOptions mount;
  for (const double heading : {0.3, 2.0, -2.8}) {
    Eigen::Isometry3d T_world_ugv = Eigen::Isometry3d::Identity();
    T_world_ugv.linear() = Eigen::AngleAxisd(heading, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    T_world_ugv.translation() = Eigen::Vector3d(1.2, -0.4, 0.0);
    Eigen::Isometry3d T_world_body = Eigen::Isometry3d::Identity();
    T_world_body.linear() = Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitX()).toRotationMatrix();
    T_world_body.translation() = Eigen::Vector3d(1.25, -0.35, 1.0);
    test::TagScene scene;
    scene.width = 752;
    scene.height = 480;
    scene.tag_size = 0.15;
    scene.T_cam_tag = (T_world_body * T_body_cam).inverse() * T_world_ugv * mount.T_ugv_tag;
    TagDetectorOptions detector_options;
    detector_options.decimate = 1.0;
    const TagDetectionResult detected = TagDetector(detector_options).detect(test::renderTagImage(scene, camera));
    ASSERT_TRUE(detected.ok);
    ASSERT_EQ(detected.detections.size(), 1u) << heading;
    const Eigen::Vector3d prior = expectedTagNormalCam(T_world_body, T_body_cam, mount.T_ugv_tag);
    const TagPose pose = estimateTagPose(detected.detections.front().corners_px, camera, scene.tag_size, TagPoseOptions{}, prior);
    ASSERT_TRUE(pose.ok()) << toString(pose.status) << ": " << pose.message;
    const TagMeasurement m = measurementFromTag(T_world_body, T_body_cam, pose.T_cam_tag, mount);
    ASSERT_TRUE(m.ok) << m.message;
    EXPECT_LT((m.z.head<2>() - T_world_ugv.translation().head<2>()).norm(), 0.005) << heading;
    EXPECT_LT(std::abs(std::remainder(m.z.z() - heading, 2.0 * M_PI)), 0.01) << heading;
  }
}

}  // namespace
}  // namespace quadtrack::target
