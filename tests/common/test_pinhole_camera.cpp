#include <gtest/gtest.h>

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

}  // namespace
}  // namespace quadtrack::common
