#include <gtest/gtest.h>

#include <cmath>

#include "target/tag_measurement.hpp"

namespace quadtrack::target {
namespace {

Eigen::Isometry3d pose(const Eigen::Vector3d& t, const Eigen::Matrix3d& R) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = t;
  return T;
}

Eigen::Matrix3d rpy(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// A downward-looking camera under the body: optical z = -body z, optical x = -body y.
Eigen::Isometry3d downCamera() {
  Eigen::Matrix3d R_body_cam;
  R_body_cam.col(0) = -Eigen::Vector3d::UnitY();
  R_body_cam.col(1) = -Eigen::Vector3d::UnitX();
  R_body_cam.col(2) = -Eigen::Vector3d::UnitZ();
  return pose(Eigen::Vector3d(0.05, 0.0, -0.03), R_body_cam);
}

TEST(TagMeasurement, RecoversTheUgvPoseOfEq3) {
  const TagMeasurementOptions options;
  const Eigen::Isometry3d T_body_cam = downCamera();
  for (const double heading : {0.0, 0.7, 2.9, -3.1, M_PI}) {
    const Eigen::Isometry3d T_world_ugv = pose(Eigen::Vector3d(2.5, -1.0, 0.0), rpy(0.0, 0.0, heading));
    const Eigen::Isometry3d T_world_body = pose(Eigen::Vector3d(2.1, -0.8, 1.0), rpy(0.05, -0.1, 0.4));
    const Eigen::Isometry3d T_cam_tag = (T_world_body * T_body_cam).inverse() * T_world_ugv * options.T_ugv_tag;
    const TagMeasurement m = measurementFromTag(T_world_body, T_body_cam, T_cam_tag, options);
    ASSERT_TRUE(m.ok) << m.message;
    EXPECT_NEAR(m.z.x(), 2.5, 1e-12);
    EXPECT_NEAR(m.z.y(), -1.0, 1e-12);
    // The heading comes back in (-π, π]: compare on the circle.
    EXPECT_NEAR(std::remainder(m.z.z() - heading, 2.0 * M_PI), 0.0, 1e-12) << heading;
    EXPECT_GT(m.z.z(), -M_PI);
    EXPECT_LE(m.z.z(), M_PI);
    EXPECT_NEAR(m.tilt, 0.0, 1e-9);
    // The prior normal is the tag's true z axis in the camera.
    const Eigen::Vector3d normal = expectedTagNormalCam(T_world_body, T_body_cam, options.T_ugv_tag, heading);
    EXPECT_LT((normal - T_cam_tag.linear().col(2)).norm(), 1e-12);
  }
}

TEST(TagMeasurement, FlatMountFacesUp) {
  const Eigen::Isometry3d T_ugv_tag = flatTagMount(0.2);
  EXPECT_LT((T_ugv_tag.linear().col(2) + Eigen::Vector3d::UnitZ()).norm(), 1e-15);  // z into the tag: down
  EXPECT_NEAR(T_ugv_tag.linear().determinant(), 1.0, 1e-15);
  EXPECT_NEAR(T_ugv_tag.translation().z(), 0.2, 1e-15);
}

TEST(TagMeasurement, RejectsATiltedUgvAndBadTransforms) {
  const TagMeasurementOptions options;
  const Eigen::Isometry3d T_body_cam = downCamera();
  const Eigen::Isometry3d T_world_body = pose(Eigen::Vector3d(0.0, 0.0, 1.0), Eigen::Matrix3d::Identity());
  const Eigen::Isometry3d T_world_ugv = pose(Eigen::Vector3d(0.3, 0.0, 0.0), rpy(0.6, 0.0, 0.0));  // rolled over
  const Eigen::Isometry3d T_cam_tag = (T_world_body * T_body_cam).inverse() * T_world_ugv * options.T_ugv_tag;
  const TagMeasurement tilted = measurementFromTag(T_world_body, T_body_cam, T_cam_tag, options);
  EXPECT_FALSE(tilted.ok);
  EXPECT_NEAR(tilted.tilt, 0.6, 1e-9);
  Eigen::Isometry3d scaled = T_cam_tag;
  scaled.linear() *= 2.0;
  EXPECT_FALSE(measurementFromTag(T_world_body, T_body_cam, scaled, options).ok);
  Eigen::Isometry3d nan = T_cam_tag;
  nan.translation().x() = NAN;
  EXPECT_FALSE(measurementFromTag(T_world_body, T_body_cam, nan, options).ok);
  TagMeasurementOptions bad = options;
  bad.max_tilt = 0.0;
  std::string error;
  EXPECT_FALSE(bad.isValid(&error));
  EXPECT_NE(error.find("max_tilt"), std::string::npos);
}

}  // namespace
}  // namespace quadtrack::target
