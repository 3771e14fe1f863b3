#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "common/pinhole_camera.hpp"
#include "support/camera_fixtures.hpp"

namespace quadtrack::common {
namespace {

TEST(PinholeCamera, UndistortInvertsProjectionOverTheWholeImage) {
  const PinholeCamera camera = test::euRocCam0();
  double worst = 0.0;
  for (double u = 0.0; u <= 752.0; u += 16.0) {
    for (double v = 0.0; v <= 480.0; v += 16.0) {
      const std::optional<Eigen::Vector2d> xy = camera.undistortPixel(Eigen::Vector2d(u, v));
      ASSERT_TRUE(xy.has_value()) << u << ", " << v;
      const Eigen::Vector2d back = *camera.project(Eigen::Vector3d(xy->x(), xy->y(), 1.0));
      worst = std::max(worst, (back - Eigen::Vector2d(u, v)).norm());
    }
  }
  // Converged to 1e-12 in normalised units: 1e-12 · f ≈ 5e-10 px.
  EXPECT_LT(worst, 1e-8);
}

TEST(PinholeCamera, ProjectsThePinholeWithoutDistortion) {
  PinholeCamera camera;
  camera.fx = 500.0;
  camera.fy = 400.0;
  camera.cx = 320.0;
  camera.cy = 240.0;
  EXPECT_FALSE(camera.hasDistortion());
  const Eigen::Vector2d uv = *camera.project(Eigen::Vector3d(0.2, -0.1, 2.0));
  EXPECT_DOUBLE_EQ(uv.x(), 320.0 + 500.0 * 0.1);
  EXPECT_DOUBLE_EQ(uv.y(), 240.0 - 400.0 * 0.05);
  EXPECT_FALSE(camera.project(Eigen::Vector3d(0.0, 0.0, -1.0)).has_value());
  EXPECT_FALSE(camera.project(Eigen::Vector3d(1.0, 0.0, 0.0)).has_value());
}

TEST(PinholeCamera, DistortionMatchesTheRadtanFormula) {
  const PinholeCamera c = test::euRocCam0();
  const double x = 0.3, y = -0.2, r2 = x * x + y * y;
  const double radial = 1.0 + c.k1 * r2 + c.k2 * r2 * r2;
  const Eigen::Vector2d d = c.distort(Eigen::Vector2d(x, y));
  EXPECT_DOUBLE_EQ(d.x(), x * radial + 2.0 * c.p1 * x * y + c.p2 * (r2 + 2.0 * x * x));
  EXPECT_DOUBLE_EQ(d.y(), y * radial + c.p1 * (r2 + 2.0 * y * y) + 2.0 * c.p2 * x * y);
}

TEST(PinholeCamera, Validation) {
  std::string error;
  EXPECT_TRUE(test::euRocCam0().isValid(&error));
  PinholeCamera camera = test::euRocCam0();
  camera.fy = -1.0;
  EXPECT_FALSE(camera.isValid(&error));
  EXPECT_NE(error.find("fy"), std::string::npos);
  camera = test::euRocCam0();
  camera.k2 = NAN;
  EXPECT_FALSE(camera.isValid(&error));
  EXPECT_FALSE(camera.undistortPixel(Eigen::Vector2d(NAN, 1.0)).has_value());
}

// A TUM-VI-like fisheye (512 × 512, 195° lens) in Kalibr's equidistant model.
PinholeCamera tumViFisheye() {
  PinholeCamera camera;
  camera.distortion_model = DistortionModel::kEquidistant;
  camera.fx = 190.97847715128717;
  camera.fy = 190.9733070521226;
  camera.cx = 254.93170605935475;
  camera.cy = 256.8974428996504;
  camera.k1 = 0.0034823894022493434;
  camera.k2 = 0.0007150348452162257;
  camera.k3 = -0.0020532361418706202;
  camera.k4 = 0.00020293673591811182;
  return camera;
}

// A stronger fisheye than TUM-VI's, so that every coefficient matters.
PinholeCamera strongFisheye() {
  PinholeCamera camera = tumViFisheye();
  camera.k1 = -0.05, camera.k2 = 0.02, camera.k3 = -0.004, camera.k4 = 0.0003;
  return camera;
}

cv::Matx33d cameraMatrix(const PinholeCamera& c) { return {c.fx, 0.0, c.cx, 0.0, c.fy, c.cy, 0.0, 0.0, 1.0}; }
cv::Vec4d fisheyeCoefficients(const PinholeCamera& c) { return {c.k1, c.k2, c.k3, c.k4}; }

// Rays over the field of view up to max_theta from the optical axis, at every azimuth.
std::vector<Eigen::Vector3d> raysUpTo(double max_theta) {
  std::vector<Eigen::Vector3d> rays;
  for (double theta = 0.0; theta <= max_theta; theta += max_theta / 40.0) {
    for (double azimuth = -3.1; azimuth < 3.2; azimuth += 0.37) {
      rays.emplace_back(std::sin(theta) * std::cos(azimuth), std::sin(theta) * std::sin(azimuth), std::cos(theta));
    }
  }
  return rays;
}

TEST(PinholeCamera, EquidistantFollowsTheKannalaBrandtFormula) {
  const PinholeCamera c = strongFisheye();
  const double x = 0.7, y = -0.4, r = std::hypot(x, y);
  const double theta = std::atan(r);
  const double theta_d = theta * (1.0 + c.k1 * std::pow(theta, 2) + c.k2 * std::pow(theta, 4) +
                                  c.k3 * std::pow(theta, 6) + c.k4 * std::pow(theta, 8));
  const Eigen::Vector2d d = c.distort(Eigen::Vector2d(x, y));
  EXPECT_NEAR(d.x(), x * theta_d / r, 1e-15);
  EXPECT_NEAR(d.y(), y * theta_d / r, 1e-15);
  EXPECT_EQ(c.distort(Eigen::Vector2d::Zero()), Eigen::Vector2d::Zero());
  // Zero coefficients still make a fisheye: radius f·θ, not the pinhole's f·tan θ.
  PinholeCamera ideal = c;
  ideal.k1 = ideal.k2 = ideal.k3 = ideal.k4 = 0.0;
  EXPECT_TRUE(ideal.hasDistortion());
  EXPECT_NEAR(ideal.distort(Eigen::Vector2d(1.0, 0.0)).x(), std::numbers::pi / 4.0, 1e-15);
}

// cv::fisheye (an independent implementation of the same model) projects, distorts and
// undistorts as we do, to 1e-9 px, over the whole field in front of the camera up to 85°.
TEST(PinholeCamera, EquidistantAgreesWithOpenCvFisheye) {
  for (const PinholeCamera& camera : {tumViFisheye(), strongFisheye()}) {
    const std::vector<Eigen::Vector3d> rays = raysUpTo(85.0 * std::numbers::pi / 180.0);
    std::vector<cv::Point3d> object_points;
    std::vector<cv::Point2d> undistorted;
    for (const Eigen::Vector3d& ray : rays) {
      object_points.emplace_back(ray.x(), ray.y(), ray.z());
      undistorted.emplace_back(ray.x() / ray.z(), ray.y() / ray.z());
    }
    std::vector<cv::Point2d> projected, distorted, back;
    cv::fisheye::projectPoints(object_points, projected, cv::Vec3d::all(0.0), cv::Vec3d::all(0.0), cameraMatrix(camera),
                               fisheyeCoefficients(camera));
    cv::fisheye::distortPoints(undistorted, distorted, cameraMatrix(camera), fisheyeCoefficients(camera));
    cv::fisheye::undistortPoints(projected, back, cameraMatrix(camera), fisheyeCoefficients(camera), cv::noArray(),
                                 cv::noArray(), cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 100, 1e-15));
    double worst_project = 0.0, worst_distort = 0.0, worst_undistort = 0.0;
    for (std::size_t i = 0; i < rays.size(); ++i) {
      const Eigen::Vector2d uv = *camera.project(rays[i]);
      worst_project = std::max(worst_project, (uv - Eigen::Vector2d(projected[i].x, projected[i].y)).norm());
      const Eigen::Vector2d xy_d = camera.distort(Eigen::Vector2d(undistorted[i].x, undistorted[i].y));
      const Eigen::Vector2d uv_d(camera.fx * xy_d.x() + camera.cx, camera.fy * xy_d.y() + camera.cy);
      worst_distort = std::max(worst_distort, (uv_d - Eigen::Vector2d(distorted[i].x, distorted[i].y)).norm());
      // Undistorted coordinates compared as ideal-pinhole pixels (f · x/z).
      const std::optional<Eigen::Vector2d> xy = camera.undistortPixel(uv, 1e-15);
      ASSERT_TRUE(xy.has_value()) << rays[i].transpose();
      const Eigen::Vector2d ours(camera.fx * xy->x(), camera.fy * xy->y());
      const Eigen::Vector2d theirs(camera.fx * back[i].x, camera.fy * back[i].y);
      worst_undistort = std::max(worst_undistort, (ours - theirs).norm() / std::max(1.0, theirs.norm() / camera.fx));
    }
    EXPECT_LT(worst_project, 1e-9);
    EXPECT_LT(worst_distort, 1e-9);
    // Relative to the ray's tan θ: at 85° one ideal pixel is 11 times farther out than at
    // the centre, and both solvers stop at the same double-precision limit in θ.
    EXPECT_LT(worst_undistort, 1e-9);
  }
}

// undistortPixel inverts project over the whole image wherever the pixel's ray is in front
// of the camera; pixels beyond 90° (TUM-VI's corners, a 195° lens) are refused.
TEST(PinholeCamera, EquidistantUndistortInvertsProjection) {
  for (const PinholeCamera& camera : {tumViFisheye(), strongFisheye()}) {
    // θ_d at 90°: the rim of the hemisphere in front of the camera, in the image.
    const double rim = camera.distort(Eigen::Vector2d(1e150, 0.0)).x();
    double worst = 0.0;
    int refused = 0;
    for (double u = 0.0; u <= 512.0; u += 8.0) {
      for (double v = 0.0; v <= 512.0; v += 8.0) {
        const std::optional<Eigen::Vector2d> xy = camera.undistortPixel(Eigen::Vector2d(u, v));
        const double theta_d = std::hypot((u - camera.cx) / camera.fx, (v - camera.cy) / camera.fy);
        EXPECT_EQ(xy.has_value(), theta_d < rim) << u << ", " << v;
        if (!xy) {
          ++refused;
          continue;
        }
        const Eigen::Vector2d back = *camera.project(xy->homogeneous());
        worst = std::max(worst, (back - Eigen::Vector2d(u, v)).norm());
      }
    }
    EXPECT_LT(worst, 1e-8);
    EXPECT_GT(refused, 0);  // the corners
  }
  // Rays up to 89.9° come back to the same ray.
  const PinholeCamera camera = strongFisheye();
  for (const Eigen::Vector3d& ray : raysUpTo(89.9 * std::numbers::pi / 180.0)) {
    const std::optional<Eigen::Vector2d> xy = camera.undistortPixel(*camera.project(ray), 1e-14);
    ASSERT_TRUE(xy.has_value()) << ray.transpose();
    EXPECT_LT((xy->homogeneous().normalized() - ray).norm(), 1e-9) << ray.transpose();
  }
}

TEST(PinholeCamera, EquidistantUndistortFailsWhereTheModelHasNoRay) {
  PinholeCamera camera = strongFisheye();
  // θ_d(π/2) ≈ 1.49 for these coefficients: a pixel farther out is behind the camera.
  EXPECT_FALSE(camera.undistortPixel(Eigen::Vector2d(camera.cx + 1.5 * camera.fx, camera.cy)).has_value());
  EXPECT_FALSE(camera.undistortPixel(Eigen::Vector2d(camera.cx + 40.0 * camera.fx, camera.cy)).has_value());
  EXPECT_EQ(*camera.undistortPixel(Eigen::Vector2d(camera.cx, camera.cy)), Eigen::Vector2d::Zero());
  // A model that folds over (θ_d falls again before 90°): the pixels past its fold have no ray.
  camera.k1 = -0.6, camera.k2 = camera.k3 = camera.k4 = 0.0;  // θ_d peaks at θ = 1/√1.8 ≈ 0.745 rad
  const double peak = 1.0 / std::sqrt(1.8);
  const double peak_d = peak * (1.0 - 0.6 * peak * peak);
  EXPECT_TRUE(camera.undistortPixel(Eigen::Vector2d(camera.cx + 0.9 * peak_d * camera.fx, camera.cy)).has_value());
  EXPECT_FALSE(camera.undistortPixel(Eigen::Vector2d(camera.cx + 1.01 * peak_d * camera.fx, camera.cy)).has_value());
  EXPECT_FALSE(camera.undistortPixel(Eigen::Vector2d(NAN, camera.cy)).has_value());
}

// The analytic Jacobian of both models against central differences.
TEST(PinholeCamera, DistortJacobianMatchesNumericalDifferences) {
  for (const PinholeCamera& camera : {test::euRocCam0(), tumViFisheye(), strongFisheye()}) {
    for (const Eigen::Vector2d& xy : {Eigen::Vector2d(0.3, -0.2), Eigen::Vector2d(-1.4, 0.9), Eigen::Vector2d(1e-3, 2e-3)}) {
      constexpr double kStep = 1e-6;
      Eigen::Matrix2d numeric;
      for (int k = 0; k < 2; ++k) {
        const Eigen::Vector2d step = kStep * Eigen::Vector2d::Unit(k);
        numeric.col(k) = (camera.distort(xy + step) - camera.distort(xy - step)) / (2.0 * kStep);
      }
      EXPECT_LT((camera.distortJacobian(xy) - numeric).cwiseAbs().maxCoeff(), 1e-8) << xy.transpose();
    }
  }
  EXPECT_EQ(tumViFisheye().distortJacobian(Eigen::Vector2d::Zero()), Eigen::Matrix2d::Identity());
}

TEST(PinholeCamera, ValidationNamesTheCoefficientTheModelDoesNotHave) {
  std::string error;
  PinholeCamera camera = tumViFisheye();
  EXPECT_TRUE(camera.isValid(&error)) << error;
  camera.p1 = 1e-3;
  EXPECT_FALSE(camera.isValid(&error));
  EXPECT_NE(error.find("p1"), std::string::npos) << error;
  camera = test::euRocCam0();
  camera.k3 = 0.01;
  EXPECT_FALSE(camera.isValid(&error));
  EXPECT_NE(error.find("k3"), std::string::npos) << error;
  camera = tumViFisheye();
  camera.k4 = INFINITY;
  EXPECT_FALSE(camera.isValid(&error));
  EXPECT_STREQ(distortionModelName(DistortionModel::kEquidistant), "equidistant");
  EXPECT_STREQ(distortionModelName(DistortionModel::kRadialTangential), "radial-tangential");
}

// The radial-tangential results are those of the formula as it was, to the bit, and
// OpenCV's plumb-bob model agrees with them.
TEST(PinholeCamera, RadtanAgreesWithOpenCvProjectPoints) {
  const PinholeCamera camera = test::euRocCam0();
  const std::vector<Eigen::Vector3d> rays = raysUpTo(50.0 * std::numbers::pi / 180.0);
  std::vector<cv::Point3d> object_points;
  for (const Eigen::Vector3d& ray : rays) object_points.emplace_back(ray.x(), ray.y(), ray.z());
  std::vector<cv::Point2d> projected;
  cv::projectPoints(object_points, cv::Vec3d::all(0.0), cv::Vec3d::all(0.0), cameraMatrix(camera),
                    cv::Vec4d(camera.k1, camera.k2, camera.p1, camera.p2), projected);
  double worst = 0.0;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    worst = std::max(worst, (*camera.project(rays[i]) - Eigen::Vector2d(projected[i].x, projected[i].y)).norm());
  }
  EXPECT_LT(worst, 1e-9);
  // Pinned to the bit to what the model computed before the equidistant model existed.
  EXPECT_EQ(*camera.undistortPixel(Eigen::Vector2d(40.0, 30.0)), Eigen::Vector2d(-0x1.e20f9051a9813p-1, -0x1.42d408ea0c7f6p-1));
  EXPECT_EQ(*camera.undistortPixel(Eigen::Vector2d(700.5, 470.25)), Eigen::Vector2d(0x1.ee3f4763389b1p-1, 0x1.49d76d8c73c13p-1));
  EXPECT_EQ(*camera.undistortPixel(Eigen::Vector2d(367.0, 10.0)), Eigen::Vector2d(-0x1.0faaa1ffb0bd3p-11, -0x1.23802445001c3p-1));
  EXPECT_EQ(*camera.project(Eigen::Vector3d(0.31, -0.27, 1.1)), Eigen::Vector2d(0x1.eb883f1484a8ap+8, 0x1.18dd847ab3bfap+7));
}

}  // namespace
}  // namespace quadtrack::common
