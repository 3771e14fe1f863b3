#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <stdexcept>
#include <utility>

#include <opencv2/core/mat.hpp>

#include "common/dense_solvers.hpp"
#include "sim/renderer.hpp"
#include "sim/texture.hpp"
#include "support/image_statistics.hpp"
#include "target/tag_detector.hpp"
#include "target/tag_measurement.hpp"
#include "target/tag_pose.hpp"

namespace quadtrack::sim {
namespace {

// ---------------------------------------------------------------------------------------
// Scene helpers

/// The room and obstacles of scenarios/paper_obstacles.yaml (wall with a hole, pillar).
RenderWorld paperObstaclesWorld() {
  RenderWorld world;
  world.bounds = {Eigen::Vector3d(-1.0, -3.5, 0.0), Eigen::Vector3d(10.0, 3.5, 2.5)};
  world.obstacles = {{Eigen::Vector3d(4.0, -2.0, 0.0), Eigen::Vector3d(4.3, -0.5, 2.5)},
                     {Eigen::Vector3d(4.0, 0.5, 0.0), Eigen::Vector3d(4.3, 2.0, 2.5)},
                     {Eigen::Vector3d(4.0, -0.5, 0.35), Eigen::Vector3d(4.3, 0.5, 2.5)},
                     {Eigen::Vector3d(6.6, 0.9, 0.0), Eigen::Vector3d(7.1, 1.4, 2.5)}};
  return world;
}

/// A 640 × 480 camera with focal length f_px, principal point at the image centre.
CameraSpec camera640(double f_px) {
  CameraSpec camera;
  camera.intrinsics.fx = camera.intrinsics.fy = f_px;
  camera.intrinsics.cx = 319.5;
  camera.intrinsics.cy = 239.5;
  return camera;
}

/// Optical-frame pose at `eye` looking at `target`, image rows down along −`up`.
Eigen::Isometry3d lookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                         const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ()) {
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = z.cross(up).normalized();
  Eigen::Isometry3d T_world_cam = Eigen::Isometry3d::Identity();
  T_world_cam.linear() << x, z.cross(x), z;
  T_world_cam.translation() = eye;
  return T_world_cam;
}

/// UGV pose on the floor at (x, y) with heading yaw (rad).
Eigen::Isometry3d ugvPose(double x, double y, double yaw) {
  Eigen::Isometry3d T_world_ugv = Eigen::Isometry3d::Identity();
  T_world_ugv.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T_world_ugv.translation() = Eigen::Vector3d(x, y, 0.0);
  return T_world_ugv;
}

/// Wraps an image for OpenCV without copying.
cv::Mat asMat(const GrayImage& image) {
  return cv::Mat(image.height, image.width, CV_8UC1, const_cast<std::uint8_t*>(image.data()));
}

double rotationAngle(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

// ---------------------------------------------------------------------------------------
// (a) Geometry: a box corner projects where the rendered edges meet.

/// Midpoints between 4-neighbour pixel centres whose surface ids are {a, b}, within
/// `radius` px of `centre` but not within `exclusion` px of it (where the edges meet).
std::vector<Eigen::Vector2d> boundaryPoints(const RenderBuffers& buffers, std::uint32_t a, std::uint32_t b,
                                            const Eigen::Vector2d& centre, double radius, double exclusion) {
  std::vector<Eigen::Vector2d> points;
  const auto is_pair = [&](std::uint32_t p, std::uint32_t q) { return (p == a && q == b) || (p == b && q == a); };
  const int width = buffers.image.width;
  const int height = buffers.image.height;
  for (int y = 0; y + 1 < height; ++y) {
    for (int x = 0; x + 1 < width; ++x) {
      const std::uint32_t here = buffers.surfaceAt(x, y);
      for (const Eigen::Vector2i& step : {Eigen::Vector2i(1, 0), Eigen::Vector2i(0, 1)}) {
        if (!is_pair(here, buffers.surfaceAt(x + step.x(), y + step.y()))) continue;
        const Eigen::Vector2d mid = Eigen::Vector2d(x, y) + 0.5 * step.cast<double>();
        const double r = (mid - centre).norm();
        if (r <= radius && r >= exclusion) points.push_back(mid);
      }
    }
  }
  return points;
}

/// Total-least-squares line n·p = c through points (undistorted pixel coordinates).
std::pair<Eigen::Vector2d, double> fitLine(const std::vector<Eigen::Vector2d>& points) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
  for (const Eigen::Vector2d& p : points) scatter += (p - mean) * (p - mean).transpose();
  const Eigen::Vector2d normal = common::symmetricEigen(scatter).vectors.col(0);  // smallest spread
  return {normal, normal.dot(mean)};
}

/// Pixel (distorted) → undistorted pixel coordinates (fx·x + cx, fy·y + cy).
Eigen::Vector2d undistortedPixel(const common::PinholeCamera& K, const Eigen::Vector2d& uv) {
  const Eigen::Vector2d xy = *K.undistortPixel(uv);
  return {K.fx * xy.x() + K.cx, K.fy * xy.y() + K.cy};
}

/// Undistorted pixel coordinates → distorted pixel.
Eigen::Vector2d distortedPixel(const common::PinholeCamera& K, const Eigen::Vector2d& uv_undistorted) {
  return *K.project(Eigen::Vector3d((uv_undistorted.x() - K.cx) / K.fx, (uv_undistorted.y() - K.cy) / K.fy, 1.0));
}

// A floating box seen obliquely through a distorting lens: the three edges at its corner
// (front|background, top|background, front|top) are located in the id buffer, straightened
// by undistortion (3D lines image to straight lines only in undistorted coordinates), fitted,
// and intersected; each pairwise intersection, back in distorted pixels, must lie within
// 0.5 px of the corner's projection. Every boundary midpoint lies within 0.5 px of the true
// edge (which passes between the two pixel centres), and along an edge that is not
// axis-aligned these quantisation errors alternate in sign and largely cancel in a
// least-squares line through ~50 of them (~0.2 px at the corner). A half-pixel convention
// error (pixel centres at +0.5) moves the corner by 0.7 px; a wrong distortion sign by several.
void expectBoxCornerWhereItsRenderedEdgesMeet(const CameraSpec& camera) {
  RenderWorld world;
  world.bounds = {Eigen::Vector3d(-1.0, -3.0, 0.0), Eigen::Vector3d(8.0, 3.0, 2.5)};
  world.obstacles = {{Eigen::Vector3d(3.0, -0.5, 0.3), Eigen::Vector3d(3.6, 0.4, 1.0)}};
  world.ugv_present = false;
  RenderOptions options;
  options.noise_sigma = 0.0;
  const Renderer renderer(world, camera, options);
  const Eigen::Vector3d corner_world(3.0, -0.5, 1.0);
  double worst = 0.0;
  for (const Eigen::Vector3d& eye : {Eigen::Vector3d(0.6, 0.3, 1.6), Eigen::Vector3d(1.2, -1.4, 1.9)}) {
    SCOPED_TRACE("eye " + std::to_string(eye.x()) + " " + std::to_string(eye.y()));
    const Eigen::Isometry3d T_world_cam = lookAt(eye, Eigen::Vector3d(3.1, -0.2, 0.8));
    const RenderBuffers buffers = renderer.renderWithDepth(Eigen::Isometry3d::Identity(), T_world_cam, 0);
    const Eigen::Vector2d corner_px = *camera.intrinsics.project(T_world_cam.inverse() * corner_world);
    const std::uint32_t front = obstacleSurfaceId(0, 0, false);
    const std::uint32_t top = obstacleSurfaceId(0, 2, true);
    // Behind the box's right edge (y = −0.5) lies the far wall or the floor; take the id
    // found just right of the corner.
    const Eigen::Vector2d probe = corner_px + Eigen::Vector2d(12.0, 0.0);
    const std::uint32_t background = buffers.surfaceAt(static_cast<int>(std::lround(probe.x())),
                                                       static_cast<int>(std::lround(probe.y())));
    ASSERT_NE(background, front);
    ASSERT_NE(background, top);
    std::vector<std::pair<Eigen::Vector2d, double>> lines;
    for (const auto& [a, b] : {std::pair{front, background}, std::pair{top, background}, std::pair{front, top}}) {
      std::vector<Eigen::Vector2d> points = boundaryPoints(buffers, a, b, corner_px, 60.0, 4.0);
      ASSERT_GE(points.size(), 20U) << "edge " << a << "|" << b;
      for (Eigen::Vector2d& p : points) p = undistortedPixel(camera.intrinsics, p);
      lines.push_back(fitLine(points));
    }
    for (std::size_t i = 0; i < lines.size(); ++i) {
      const auto& [n1, c1] = lines[i];
      const auto& [n2, c2] = lines[(i + 1) % lines.size()];
      Eigen::Matrix2d A;
      A << n1.transpose(), n2.transpose();
      const Eigen::Vector2d meet = distortedPixel(camera.intrinsics, A.inverse() * Eigen::Vector2d(c1, c2));
      EXPECT_LT((meet - corner_px).norm(), 0.5) << "lines " << i << ", " << (i + 1) % 3 << " meet at "
                                                << meet.transpose() << ", corner at " << corner_px.transpose();
      worst = std::max(worst, (meet - corner_px).norm());
    }
  }
  ::testing::Test::RecordProperty("corner_worst_error_px", std::to_string(worst));
}

TEST(Renderer, BoxCornerProjectsWhereItsRenderedEdgesMeet) {
  CameraSpec camera = camera640(480.0);
  camera.intrinsics.cx = 322.3;
  camera.intrinsics.cy = 236.8;
  camera.intrinsics.k1 = -0.12;
  camera.intrinsics.k2 = 0.02;
  camera.intrinsics.p1 = 8e-4;
  camera.intrinsics.p2 = -5e-4;
  expectBoxCornerWhereItsRenderedEdgesMeet(camera);
}

/// A 640 × 480 fisheye (Kalibr's equidistant model) with focal length f_px.
CameraSpec fisheye640(double f_px) {
  CameraSpec camera = camera640(f_px);
  camera.intrinsics.distortion_model = common::DistortionModel::kEquidistant;
  camera.intrinsics.k1 = -0.02;
  camera.intrinsics.k2 = 0.004;
  camera.intrinsics.k3 = -0.001;
  camera.intrinsics.k4 = 1e-4;
  return camera;
}

// The same through a fisheye lens (equidistant), whose edges curve far more.
TEST(Renderer, BoxCornerProjectsWhereItsRenderedEdgesMeetThroughAFisheye) {
  CameraSpec camera = fisheye640(420.0);
  camera.intrinsics.cx = 322.3;
  camera.intrinsics.cy = 236.8;
  expectBoxCornerWhereItsRenderedEdgesMeet(camera);
}

// The depth buffer holds the z of the hit in the camera frame: along the optical axis it
// is the distance to the wall the camera faces (to float precision, 1e-7 relative).
TEST(Renderer, DepthBufferHoldsTheOpticalDepth) {
  RenderWorld world = paperObstaclesWorld();
  world.ugv_present = false;
  const CameraSpec camera = camera640(450.0);
  const Eigen::Isometry3d T_world_cam = lookAt(Eigen::Vector3d(7.5, 0.0, 1.2), Eigen::Vector3d(10.0, 0.0, 1.2));
  const RenderBuffers buffers = Renderer(world, camera, RenderOptions{}).renderWithDepth(
      Eigen::Isometry3d::Identity(), T_world_cam, 0);
  // Pixel (319.5, 239.5) is the principal point; its four neighbours all look at x = 10.
  for (const auto& [x, y] : {std::pair{319, 239}, std::pair{320, 240}, std::pair{100, 50}, std::pair{600, 400}}) {
    const Eigen::Vector3d ray_cam((x - 319.5) / 450.0, (y - 239.5) / 450.0, 1.0);
    const Eigen::Vector3d ray_world = T_world_cam.linear() * ray_cam;
    const double depth = (10.0 - 7.5) / ray_world.x();  // ray_cam has z = 1
    EXPECT_NEAR(buffers.depthAt(x, y), depth, 1e-5);
    EXPECT_EQ(buffers.surfaceAt(x, y), roomSurfaceId(0, true));
  }
}

// ---------------------------------------------------------------------------------------
// (b) Stereo: disparity of wall features equals f·b/depth.

/// Minimum eigenvalue of the structure tensor of image I (gradients by central
/// differences, summed over a (2·half + 1)² window): Shi and Tomasi's cornerness.
std::vector<double> minEigenvalueMap(const GrayImage& image, int half) {
  const int w = image.width;
  const int h = image.height;
  std::vector<double> gxx(static_cast<std::size_t>(w) * h, 0.0), gxy(gxx.size(), 0.0), gyy(gxx.size(), 0.0);
  for (int y = 1; y + 1 < h; ++y) {
    for (int x = 1; x + 1 < w; ++x) {
      const double gx = 0.5 * (image.at(x + 1, y) - image.at(x - 1, y));
      const double gy = 0.5 * (image.at(x, y + 1) - image.at(x, y - 1));
      const std::size_t i = static_cast<std::size_t>(y) * w + x;
      gxx[i] = gx * gx, gxy[i] = gx * gy, gyy[i] = gy * gy;
    }
  }
  std::vector<double> cornerness(gxx.size(), 0.0);
  for (int y = half + 1; y + half + 1 < h; ++y) {
    for (int x = half + 1; x + half + 1 < w; ++x) {
      double a = 0.0, b = 0.0, c = 0.0;
      for (int dy = -half; dy <= half; ++dy) {
        for (int dx = -half; dx <= half; ++dx) {
          const std::size_t i = static_cast<std::size_t>(y + dy) * w + (x + dx);
          a += gxx[i], b += gxy[i], c += gyy[i];
        }
      }
      // Smaller eigenvalue of [a b; b c].
      cornerness[static_cast<std::size_t>(y) * w + x] = 0.5 * (a + c) - std::sqrt(0.25 * (a - c) * (a - c) + b * b);
    }
  }
  return cornerness;
}

/// Shi-Tomasi features: local maxima of the cornerness above quality · max, strongest
/// first, none closer than min_distance px to a stronger one (goodFeaturesToTrack's rule).
std::vector<Eigen::Vector2i> goodFeatures(const GrayImage& image, double quality, double min_distance) {
  const std::vector<double> cornerness = minEigenvalueMap(image, 2);
  const double threshold = quality * *std::max_element(cornerness.begin(), cornerness.end());
  std::vector<std::pair<double, Eigen::Vector2i>> candidates;
  for (int y = 1; y + 1 < image.height; ++y) {
    for (int x = 1; x + 1 < image.width; ++x) {
      const double value = cornerness[static_cast<std::size_t>(y) * image.width + x];
      if (value <= threshold) continue;
      bool is_max = true;
      for (int dy = -1; dy <= 1 && is_max; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          if (cornerness[static_cast<std::size_t>(y + dy) * image.width + x + dx] > value) is_max = false;
        }
      }
      if (is_max) candidates.push_back({value, Eigen::Vector2i(x, y)});
    }
  }
  std::sort(candidates.begin(), candidates.end(), [](const auto& p, const auto& q) { return p.first > q.first; });
  std::vector<Eigen::Vector2i> features;
  for (const auto& [value, p] : candidates) {
    const bool far = std::all_of(features.begin(), features.end(), [&](const Eigen::Vector2i& q) {
      return (p - q).cast<double>().norm() >= min_distance;
    });
    if (far) features.push_back(p);
  }
  return features;
}

/// Sum of squared differences between the (2·half + 1)² patch of `left` at (x, y) and that
/// of `right` at (x − disparity, y).
double patchSsd(const GrayImage& left, const GrayImage& right, int x, int y, int disparity, int half) {
  double ssd = 0.0;
  for (int dy = -half; dy <= half; ++dy) {
    for (int dx = -half; dx <= half; ++dx) {
      const double diff = left.at(x + dx, y + dy) - right.at(x + dx - disparity, y + dy);
      ssd += diff * diff;
    }
  }
  return ssd;
}

/// The right image's grey level at row y, column u (linear interpolation along the row).
double rowSample(const GrayImage& image, double u, int y) {
  const int u0 = static_cast<int>(std::floor(u));
  const double w = u - u0;
  return (1.0 - w) * image.at(u0, y) + w * image.at(u0 + 1, y);
}

/// Disparity (px) of the left patch at (x, y) in the rectified right image: the integer
/// minimum of the SSD over [0, max_disparity], refined by Gauss-Newton on the SSD with the
/// right image interpolated along the row (1-D Lucas-Kanade; a parabola through the SSD
/// would be biased towards integers, "pixel locking", on sharp-edged texture).
double matchDisparity(const GrayImage& left, const GrayImage& right, int x, int y, int half, int max_disparity) {
  std::vector<double> ssd(static_cast<std::size_t>(max_disparity) + 1);
  for (int d = 0; d <= max_disparity; ++d) ssd[d] = patchSsd(left, right, x, y, d, half);
  double disparity = static_cast<double>(std::min_element(ssd.begin(), ssd.end()) - ssd.begin());
  for (int iteration = 0; iteration < 10; ++iteration) {
    double gradient_sq = 0.0, gradient_error = 0.0;
    for (int dy = -half; dy <= half; ++dy) {
      for (int dx = -half; dx <= half; ++dx) {
        const double u = x + dx - disparity;
        // ∂R(u)/∂u by central difference, which is also ∂e/∂d for e = L(x) − R(x − d).
        const double g = 0.5 * (rowSample(right, u + 1.0, y + dy) - rowSample(right, u - 1.0, y + dy));
        const double e = left.at(x + dx, y + dy) - rowSample(right, u, y + dy);
        gradient_sq += g * g, gradient_error += g * e;
      }
    }
    if (!(gradient_sq > 0.0)) break;
    const double step = -gradient_error / gradient_sq;
    disparity = std::clamp(disparity + step, 1.0, max_disparity - 1.0);
    if (std::abs(step) < 1e-4) break;
  }
  return disparity;
}

// A rectified pair 50 mm apart looks at the room's end wall at 15° yaw (so depth varies
// across the image). Features on the wall are block-matched along their row; the disparity
// must equal f·b/Z with Z from the depth buffer, within 0.5 px. Budget: with n × n
// supersampling an edge's coverage, hence its apparent position, is quantised to 1/n px in
// each image, so with n = 4 a patch's disparity may be off by up to 2 · 1/(2n) = 0.25 px,
// plus ~0.05 px from the σ = 1 noise over a 15 × 15 patch. A baseline error of 10 %, or the
// right camera offset the wrong way, moves it by ≥ 0.8 px (f·b/Z ≥ 8 px here).
TEST(Renderer, StereoDisparityMatchesDepth) {
  RenderWorld world = paperObstaclesWorld();
  world.ugv_present = false;
  const double f_px = 470.0;
  const double baseline_m = 0.05;
  const CameraSpec camera = camera640(f_px);
  RenderOptions options;
  options.supersampling = 4;
  options.noise_sigma = 1.0;
  options.threads = 2;
  const Renderer renderer(world, camera, options);
  const Eigen::Vector3d eye(7.6, 0.3, 1.2);
  const Eigen::Vector3d forward(std::cos(0.26), std::sin(0.26), 0.0);
  const Eigen::Isometry3d T_world_left = lookAt(eye, eye + forward);
  const Eigen::Isometry3d T_world_right = T_world_left * Eigen::Translation3d(baseline_m, 0.0, 0.0);
  const RenderBuffers left = renderer.renderWithDepth(Eigen::Isometry3d::Identity(), T_world_left, 0);
  const GrayImage right = renderer.render(Eigen::Isometry3d::Identity(), T_world_right, 0);

  constexpr int kHalf = 7;
  constexpr int kMaxDisparity = 24;
  const std::uint32_t wall = roomSurfaceId(0, true);
  int matched = 0;
  double worst = 0.0;
  for (const Eigen::Vector2i& p : goodFeatures(left.image, 0.02, 15.0)) {
    if (p.x() < kHalf + kMaxDisparity || p.x() + kHalf >= camera.width || p.y() < kHalf ||
        p.y() + kHalf >= camera.height) {
      continue;
    }
    bool on_wall = true;
    for (int dy = -kHalf; dy <= kHalf; ++dy) {
      for (int dx = -kHalf - kMaxDisparity; dx <= kHalf; ++dx) on_wall &= left.surfaceAt(p.x() + dx, p.y() + dy) == wall;
    }
    if (!on_wall) continue;
    const double expected = f_px * baseline_m / left.depthAt(p.x(), p.y());
    const double measured = matchDisparity(left.image, right, p.x(), p.y(), kHalf, kMaxDisparity);
    worst = std::max(worst, std::abs(measured - expected));
    EXPECT_NEAR(measured, expected, 0.5) << "feature at " << p.transpose();
    ++matched;
  }
  EXPECT_GE(matched, 30) << "too few wall features to test";
  RecordProperty("stereo_features", matched);
  RecordProperty("stereo_worst_error_px", std::to_string(worst));
}

// ---------------------------------------------------------------------------------------
// (c) The tag on the UGV is detected and its pose recovered.

// The renderer's default mount must be the tag measurement's, or every measurement of
// the closed loop would be off by the difference.
TEST(Renderer, DefaultTagMountIsTheMeasurementConvention) {
  const Eigen::Isometry3d rendered = TagAppearance{}.T_ugv_tag;
  const Eigen::Isometry3d measured = target::flatTagMount(0.2);
  EXPECT_TRUE(rendered.isApprox(measured, 1e-15)) << rendered.matrix() << "\n" << measured.matrix();
  EXPECT_DOUBLE_EQ(rendered.translation().z(), UgvAppearance{}.body_size_m.z());
}

// A downward camera (640 × 480, f = 600 px, mild distortion) trailing the UGV: its line of
// sight 0.5 rad (29°) from the tag's normal, at 0.5, 1, 2, 3 m. Error budget at 3 m, where
// the black square spans ~0.218·600/3 ≈ 44 px and apriltag's corners are good to ~0.15 px:
// range 3 m · 0.15 / 44 ≈ 1 cm; rotation, from the corners' perspective foreshortening,
// ≈ 0.27° per 0.05 px of corner noise at this obliquity (IPPE on noisy projected corners)
// ≈ 0.8°. Seen face-on instead the tilt is ~4× less observable (1° per 0.05 px at 3 m),
// which no detector's corners make fit 2°, so the camera is not straight above the tag.
TEST(Renderer, TagOnTheUgvIsDetectedWithAccuratePose) {
  RenderWorld world = paperObstaclesWorld();
  CameraSpec camera = camera640(600.0);
  camera.intrinsics.k1 = -0.05;
  camera.intrinsics.k2 = 0.01;
  RenderOptions options;
  options.supersampling = 2;
  options.threads = 2;
  const Renderer renderer(world, camera, options);
  const target::TagDetector detector(target::TagDetectorOptions{});
  const Eigen::Isometry3d T_world_ugv = ugvPose(2.0, 0.4, 0.5);
  const Eigen::Isometry3d T_world_tag = T_world_ugv * world.tag.T_ugv_tag;
  constexpr double kViewAngle = 0.5;  // rad between the line of sight and the tag's normal
  std::uint64_t frame = 0;
  for (const double distance : {0.5, 1.0, 2.0, 3.0}) {
    SCOPED_TRACE("distance " + std::to_string(distance));
    // Behind the tag (−x world) and above it, looking at it, then turned 0.1 rad about the
    // camera's y axis so that the tag lies off the image centre.
    const Eigen::Vector3d eye =
        T_world_tag.translation() + distance * Eigen::Vector3d(-std::sin(kViewAngle), 0.0, std::cos(kViewAngle));
    Eigen::Isometry3d T_world_cam = lookAt(eye, T_world_tag.translation(), Eigen::Vector3d::UnitX());
    T_world_cam.linear() = T_world_cam.linear() * Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY()).toRotationMatrix();
    const Eigen::Isometry3d T_cam_tag_true = T_world_cam.inverse() * T_world_tag;
    ASSERT_NEAR(T_cam_tag_true.translation().norm(), distance, 1e-9);

    const GrayImage image = renderer.render(T_world_ugv, T_world_cam, frame++);
    const target::TagDetectionResult result = detector.detect(asMat(image));
    ASSERT_TRUE(result.ok) << result.message;
    ASSERT_EQ(result.detections.size(), 1U);
    EXPECT_EQ(result.detections[0].id, world.tag.id);
    const target::TagPose pose = target::estimateTagPose(result.detections[0].corners_px, camera.intrinsics,
                                                         world.tag.size_m, target::TagPoseOptions{},
                                                         Eigen::Vector3d(T_cam_tag_true.linear().col(2)));
    ASSERT_TRUE(pose.ok()) << target::toString(pose.status) << ": " << pose.message;
    const double position_error = (pose.T_cam_tag.translation() - T_cam_tag_true.translation()).norm();
    const double angle_error = rotationAngle(pose.T_cam_tag.linear(), T_cam_tag_true.linear());
    EXPECT_LT(position_error, 0.02);
    EXPECT_LT(angle_error, 2.0 * M_PI / 180.0);
    RecordProperty("tag_error_m_at_" + std::to_string(distance), std::to_string(position_error));
    RecordProperty("tag_error_deg_at_" + std::to_string(distance), std::to_string(angle_error * 180.0 / M_PI));
  }
}

// The printed square of tag36h11 has a white outer ring and a black ring inside it
// (apriltag's layout: 10 cells, black border 8 wide), with cells of size / 8.
TEST(Texture, TagCodeHasWhiteAndBlackBorders) {
  TagAppearance tag;
  tag.size_m = 0.16;
  const TagCodeTexture code = makeTagCodeTexture(tag);
  ASSERT_EQ(code.cells_per_side, 10);
  EXPECT_DOUBLE_EQ(code.cell_m, 0.02);
  const auto cell = [&](int col, int row) { return code.albedo[static_cast<std::size_t>(row) * 10 + col]; };
  for (int k = 0; k < 10; ++k) {
    for (const auto& [col, row] : {std::pair{k, 0}, std::pair{k, 9}, std::pair{0, k}, std::pair{9, k}}) {
      EXPECT_FLOAT_EQ(cell(col, row), static_cast<float>(tag.white_albedo));
    }
  }
  for (int k = 1; k < 9; ++k) {
    for (const auto& [col, row] : {std::pair{k, 1}, std::pair{k, 8}, std::pair{1, k}, std::pair{8, k}}) {
      EXPECT_FLOAT_EQ(cell(col, row), static_cast<float>(tag.black_albedo));
    }
  }
  double albedo = 0.0;
  EXPECT_TRUE(code.albedoAt(-0.099, 0.099, &albedo));  // inside the 0.2 m printed square
  EXPECT_FALSE(code.albedoAt(0.101, 0.0, &albedo));
}

// ---------------------------------------------------------------------------------------
// (d) Determinism.

struct DeterminismScene {
  RenderWorld world = paperObstaclesWorld();
  CameraSpec camera = camera640(450.0);
  Eigen::Isometry3d T_world_ugv = ugvPose(2.5, 0.2, 0.3);
  Eigen::Isometry3d T_world_cam = lookAt(Eigen::Vector3d(0.5, 0.1, 1.3), Eigen::Vector3d(3.0, 0.2, 0.3));
};

TEST(Renderer, SameInputsGiveIdenticalImagesForAnyThreadCount) {
  DeterminismScene scene;
  scene.camera.intrinsics.k1 = -0.1;  // the table-driven ray path
  RenderOptions options;
  options.supersampling = 2;
  options.motion_blur_samples = 3;
  Eigen::Isometry3d T_world_cam_close = scene.T_world_cam * Eigen::Translation3d(0.02, 0.0, 0.0);
  const Renderer one_thread(scene.world, scene.camera, options);
  options.threads = 2;
  const Renderer two_threads(scene.world, scene.camera, options);
  options.threads = 5;  // more threads than cores: still the same pixels
  const Renderer five_threads(scene.world, scene.camera, options);
  const RenderBuffers reference = one_thread.renderBlurred(scene.T_world_ugv, scene.T_world_cam, T_world_cam_close, 7);
  for (const Renderer* renderer : {&one_thread, &two_threads, &five_threads}) {
    const RenderBuffers again = renderer->renderBlurred(scene.T_world_ugv, scene.T_world_cam, T_world_cam_close, 7);
    EXPECT_TRUE(again.image == reference.image) << renderer->options().threads << " threads";
    EXPECT_EQ(again.depth_m, reference.depth_m);
    EXPECT_EQ(again.surface_id, reference.surface_id);
  }
  EXPECT_TRUE(renderView(scene.world, scene.T_world_ugv, scene.T_world_cam, scene.camera, options, 3) ==
              two_threads.render(scene.T_world_ugv, scene.T_world_cam, 3));
}

// The renderer skips, per frame, every box and the UGV that lie wholly outside the camera's
// field of view. A camera whose image is the middle of a wider one (same focal length, the
// principal point moved by the margin: the same rays, bit for bit) must see exactly what the
// wider camera sees there, where the wider camera culls nothing the narrow one needs. Over
// poses all around the obstacles and the UGV, boxes and the UGV straddle the narrow view's
// edges and lie behind it; a cull that dropped a box still in view would show as a
// difference in the id buffer along an edge.
TEST(Renderer, CullingOutOfViewGeometryChangesNoPixel) {
  RenderWorld world = paperObstaclesWorld();
  // 320 × 240 at f = 150 px: the field of view of 640 × 480 at 300 px, a quarter of the pixels.
  CameraSpec narrow = camera640(150.0);
  narrow.width = 320;
  narrow.height = 240;
  narrow.intrinsics.cx = 159.5;
  narrow.intrinsics.cy = 119.5;
  CameraSpec wide = narrow;
  constexpr int kMargin = 120;
  wide.width = narrow.width + 2 * kMargin;
  wide.height = narrow.height + 2 * kMargin;
  wide.intrinsics.cx = narrow.intrinsics.cx + kMargin;
  wide.intrinsics.cy = narrow.intrinsics.cy + kMargin;
  RenderOptions options;
  options.noise_sigma = 0.0;  // the noise is keyed by pixel index, which differs
  const Renderer narrow_renderer(world, narrow, options);
  const Renderer wide_renderer(world, wide, options);
  const Eigen::Isometry3d T_world_ugv = ugvPose(5.0, 1.0, 0.4);
  // Orbits around the obstacles, then views with the UGV near the narrow image's edges.
  std::vector<Eigen::Isometry3d> poses;
  for (int k = 0; k < 24; ++k) {
    const double angle = 0.26 * k;
    const Eigen::Vector3d eye(5.0 + 2.5 * std::cos(angle), 0.8 * std::sin(angle), 0.4 + 0.07 * k);
    poses.push_back(lookAt(eye, Eigen::Vector3d(5.0 + 1.5 * std::sin(2.0 * angle), std::cos(angle), 0.8)));
  }
  const Eigen::Vector3d ugv_centre = T_world_ugv.translation() + Eigen::Vector3d(0.0, 0.0, 0.1);
  for (int k = 0; k < 16; ++k) {
    const double angle = 0.4 * k;
    const Eigen::Vector3d eye = ugv_centre + Eigen::Vector3d(0.9 * std::cos(angle), 0.9 * std::sin(angle), 0.8);
    const Eigen::Vector3d aside(std::cos(1.7 * k), std::sin(1.7 * k), 0.0);
    poses.push_back(lookAt(eye, ugv_centre + (1.0 + 0.03 * k) * aside));
  }
  int straddling = 0;      // views with obstacle or UGV pixels both inside and outside the narrow image
  int ugv_straddling = 0;  // the same for the UGV alone
  for (std::size_t pose = 0; pose < poses.size(); ++pose) {
    const RenderBuffers inner = narrow_renderer.renderWithDepth(T_world_ugv, poses[pose], 0);
    const RenderBuffers outer = wide_renderer.renderWithDepth(T_world_ugv, poses[pose], 0);
    std::array<bool, 4> seen{};  // object inside, outside; UGV inside, outside
    for (int y = 0; y < wide.height; ++y) {
      for (int x = 0; x < wide.width; ++x) {
        const std::uint32_t id = outer.surfaceAt(x, y);
        const bool in_narrow =
            x >= kMargin && x < kMargin + narrow.width && y >= kMargin && y < kMargin + narrow.height;
        seen[in_narrow ? 0 : 1] |= id >= kSurfaceUgvBody;
        seen[in_narrow ? 2 : 3] |= id == kSurfaceUgvBody || id == kSurfaceTag;
        if (!in_narrow) continue;
        ASSERT_EQ(inner.surfaceAt(x - kMargin, y - kMargin), id) << "pose " << pose << " at " << x << ", " << y;
        ASSERT_EQ(inner.depthAt(x - kMargin, y - kMargin), outer.depthAt(x, y));
        ASSERT_EQ(inner.image.at(x - kMargin, y - kMargin), outer.image.at(x, y));
      }
    }
    straddling += seen[0] && seen[1];
    ugv_straddling += seen[2] && seen[3];
  }
  EXPECT_GE(ugv_straddling, 5) << "the poses must put the UGV across the narrow view's edges";
  EXPECT_GE(straddling, 30) << "the poses must put objects across the narrow view's edges";
}

// Tile shortcuts: rays are cast in tiles, and a tile whose rays all meet one face first (a
// room face, or an obstacle's) skips every other test; a row segment of the image-space
// exposure whose motion is bounded under half a pixel skips the per-pixel flows. They must
// change no pixel, depth or id anywhere, for sharp and exposed frames: exposed while turning
// by 20 mrad (every pixel moves 1.5 px or more) and by 6 mrad while moving 2 mm (0.45 px at
// the image centre, twice that at its edges, more near the camera: half a pixel is crossed).
// The poses look across room edges and corners (tiles that straddle two faces, where the
// one-face test must refuse), at obstacles and the UGV from near and far (tiles that straddle
// a face's edge, an object's image rectangle or the UGV's sphere, and faces with other boxes
// behind them), and from just inside a wall. Besides the paper's obstacles (a wall of boxes
// that touch), the world holds boxes flush with the ceiling from outside and from inside,
// one through a side wall (faces that tie with a room face, which the room wins), a plate
// flush with the lintel's front (faces that tie with each other) and a block beside the
// hole that stands out of the wall towards the camera (a neighbour off the face's plane).
TEST(Renderer, TileShortcutsChangeNoPixel) {
  RenderWorld world = paperObstaclesWorld();
  world.obstacles.push_back({Eigen::Vector3d(1.0, -1.0, 2.5), Eigen::Vector3d(2.0, 0.0, 3.0)});   // on the ceiling
  world.obstacles.push_back({Eigen::Vector3d(1.0, 1.0, 2.0), Eigen::Vector3d(2.0, 2.0, 2.5)});    // under it
  world.obstacles.push_back({Eigen::Vector3d(8.0, 3.0, 0.5), Eigen::Vector3d(8.5, 4.0, 1.5)});    // through a wall
  world.obstacles.push_back({Eigen::Vector3d(3.5, 0.5, 0.35), Eigen::Vector3d(4.3, 0.8, 1.0)});   // beside the hole
  // First of all, a plate inside the lintel over the hole, flush with its front: where both
  // fronts meet a ray at the same distance, the first box in the list is drawn.
  world.obstacles.insert(world.obstacles.begin(), {Eigen::Vector3d(4.0, -0.3, 1.0), Eigen::Vector3d(4.1, 0.3, 1.4)});
  // 160 × 120, the 640 × 480 view at 300 px, in 150 tiles of 16 × 8 pixels (320 × 240 took
  // 42 s under ThreadSanitizer).
  CameraSpec camera = camera640(75.0);
  camera.width = 160;
  camera.height = 120;
  camera.intrinsics.cx = 79.5;
  camera.intrinsics.cy = 59.5;
  RenderOptions options;
  options.motion_blur_model = MotionBlurModel::kImageSpace;
  options.motion_blur_samples = 8;
  const Renderer tiled(world, camera, options);
  options.tile_shortcuts = false;
  const Renderer untiled(world, camera, options);
  const Eigen::Isometry3d T_world_ugv = ugvPose(2.0, -1.0, 0.7);
  std::vector<Eigen::Isometry3d> poses;
  const Eigen::Vector3d room_min = world.bounds.min;
  const Eigen::Vector3d room_max = world.bounds.max;
  for (int k = 0; k < 8; ++k) {  // at the room's eight corners, from its middle and from near them
    const Eigen::Vector3d corner((k & 1) ? room_max.x() : room_min.x(), (k & 2) ? room_max.y() : room_min.y(),
                                 (k & 4) ? room_max.z() : room_min.z());
    poses.push_back(lookAt(Eigen::Vector3d(2.0, 0.3, 1.2), corner));
    poses.push_back(lookAt(0.85 * corner + 0.15 * Eigen::Vector3d(2.0, 0.3, 1.2), corner + Eigen::Vector3d(0.1, 0.2, 0.0)));
  }
  for (int k = 0; k < 12; ++k) {  // orbits of the wall and pillar, and views down at the UGV
    const double angle = 0.5 * k;
    poses.push_back(lookAt(Eigen::Vector3d(5.0 + 2.8 * std::cos(angle), 1.2 * std::sin(angle), 0.3 + 0.18 * k),
                           Eigen::Vector3d(5.5, 0.5 * std::cos(angle), 1.0)));
    const Eigen::Vector3d above_ugv = T_world_ugv.translation() + Eigen::Vector3d(0.3 * std::cos(angle), 0.3, 0.6 + 0.1 * k);
    poses.push_back(lookAt(above_ugv, T_world_ugv.translation() + Eigen::Vector3d(0.2 * std::sin(angle), 0.0, 0.0),
                           Eigen::Vector3d::UnitX()));
  }
  for (int k = 0; k < 6; ++k) {  // up at the ceiling's boxes, across at the box through the wall
    poses.push_back(lookAt(Eigen::Vector3d(0.5 + 0.4 * k, -0.5 + 0.3 * k, 0.8 + 0.2 * k), Eigen::Vector3d(1.5, 0.5, 2.5)));
    poses.push_back(lookAt(Eigen::Vector3d(6.0 + 0.5 * k, 0.5 * k - 1.0, 1.0), Eigen::Vector3d(8.25, 3.5, 1.0)));
  }
  for (int k = 0; k < 4; ++k) {  // close to the box through the wall; past the one beside the hole at the lintel
    poses.push_back(lookAt(Eigen::Vector3d(7.2 + 0.1 * k, 3.1 - 0.2 * k, 1.0), Eigen::Vector3d(8.0, 3.5, 1.0 + 0.1 * k)));
    poses.push_back(lookAt(Eigen::Vector3d(2.8 + 0.2 * k, 1.6 + 0.1 * k, 0.9), Eigen::Vector3d(4.0, 0.3, 0.8 + 0.1 * k)));
  }
  poses.push_back(lookAt(Eigen::Vector3d(3.999, 0.0, 1.0), Eigen::Vector3d(0.0, 0.0, 1.0)));  // just before the wall
  poses.push_back(lookAt(Eigen::Vector3d(-0.999, 3.4, 2.4), Eigen::Vector3d(5.0, 0.0, 0.0)));  // 1 mm from three faces
  for (std::size_t pose = 0; pose < poses.size(); ++pose) {
    const RenderBuffers sharp = tiled.renderWithDepth(T_world_ugv, poses[pose], pose);
    const RenderBuffers sharp_reference = untiled.renderWithDepth(T_world_ugv, poses[pose], pose);
    ASSERT_TRUE(sharp.image == sharp_reference.image) << "pose " << pose;
    ASSERT_EQ(sharp.depth_m, sharp_reference.depth_m) << "pose " << pose;
    ASSERT_EQ(sharp.surface_id, sharp_reference.surface_id) << "pose " << pose;
    const Eigen::Isometry3d turning = poses[pose] * Eigen::AngleAxisd(0.02, Eigen::Vector3d::UnitY());
    const Eigen::Isometry3d drifting =
        poses[pose] * Eigen::Translation3d(0.002, 0.0, 0.001) * Eigen::AngleAxisd(0.006, Eigen::Vector3d::UnitX());
    for (const Eigen::Isometry3d& T_world_cam_close : {turning, drifting}) {
      const RenderBuffers exposed = tiled.renderBlurred(T_world_ugv, poses[pose], T_world_cam_close, pose);
      const RenderBuffers exposed_reference = untiled.renderBlurred(T_world_ugv, poses[pose], T_world_cam_close, pose);
      ASSERT_TRUE(exposed.image == exposed_reference.image) << "pose " << pose;
      ASSERT_EQ(exposed.surface_id, exposed_reference.surface_id) << "pose " << pose;
    }
  }
}

// Frames differ only by their noise: without noise two frame indices render the same
// image. With σ = 2 two frames' difference has mean 0 (same scene, independent noise) and
// standard deviation √2·√(σ² + 1/12) (noise plus rounding, which σ ≫ 1 dithers; nothing
// clips: grey levels stay in [10, 225]); over 3·10⁵ pixels the mean is known to ±0.005
// (1σ) and the deviation to 0.2 %: ±0.03 and ±5 % leave room for the Irwin-Hall shape. A
// frame's difference to the noise-free image never exceeds the noise bound 2√3σ plus one
// level of rounding.
TEST(Renderer, FrameIndexChangesTheNoiseOnly) {
  const DeterminismScene scene;
  RenderOptions clean;
  clean.noise_sigma = 0.0;
  const Renderer noiseless(scene.world, scene.camera, clean);
  const GrayImage clean0 = noiseless.render(scene.T_world_ugv, scene.T_world_cam, 0);
  EXPECT_TRUE(clean0 == noiseless.render(scene.T_world_ugv, scene.T_world_cam, 1));

  RenderOptions noisy;
  constexpr double kSigma = 2.0;
  noisy.noise_sigma = kSigma;
  const Renderer renderer(scene.world, scene.camera, noisy);
  const GrayImage frame0 = renderer.render(scene.T_world_ugv, scene.T_world_cam, 0);
  const GrayImage frame1 = renderer.render(scene.T_world_ugv, scene.T_world_cam, 1);
  double sum = 0.0, sum_sq = 0.0;
  int worst = 0;
  for (std::size_t i = 0; i < clean0.pixels.size(); ++i) {
    const int diff = frame0.pixels[i] - frame1.pixels[i];
    sum += diff, sum_sq += diff * diff;
    worst = std::max({worst, std::abs(frame0.pixels[i] - clean0.pixels[i]), std::abs(frame1.pixels[i] - clean0.pixels[i])});
  }
  const double n = static_cast<double>(clean0.pixels.size());
  const double mean = sum / n;
  const double std_dev = std::sqrt(sum_sq / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.03);
  const double expected_std = std::sqrt(2.0) * std::sqrt(kSigma * kSigma + 1.0 / 12.0);
  EXPECT_NEAR(std_dev, expected_std, 0.05 * expected_std);
  EXPECT_LE(worst, static_cast<int>(std::floor(2.0 * std::sqrt(3.0) * kSigma)) + 1);
  // A different noise seed gives different noise for the same frame index.
  noisy.noise_seed = 99;
  EXPECT_FALSE(Renderer(scene.world, scene.camera, noisy).render(scene.T_world_ugv, scene.T_world_cam, 0) == frame0);
}

// Motion blur is the mean of sharp images at the exposure's sample poses (midpoints of
// equal parts, slerp/lerp): each sharp image rounds by ≤ 0.5 grey levels and the blurred
// one by ≤ 0.5, so they agree within 1 level (no noise, nothing clips).
TEST(Renderer, MotionBlurAveragesTheExposurePoses) {
  const DeterminismScene scene;
  RenderOptions options;
  options.noise_sigma = 0.0;
  options.motion_blur_samples = 4;
  options.threads = 2;
  const Renderer renderer(scene.world, scene.camera, options);
  Eigen::Isometry3d T_world_cam_close = scene.T_world_cam;
  T_world_cam_close.linear() = T_world_cam_close.linear() * Eigen::AngleAxisd(0.03, Eigen::Vector3d::UnitY());
  T_world_cam_close.translation() += Eigen::Vector3d(0.0, 0.05, 0.0);
  const GrayImage blurred = renderer.renderBlurred(scene.T_world_ugv, scene.T_world_cam, T_world_cam_close, 0).image;
  std::vector<double> mean(blurred.pixels.size(), 0.0);
  const Eigen::Quaterniond q_open(scene.T_world_cam.linear());
  const Eigen::Quaterniond q_close(T_world_cam_close.linear());
  for (int k = 0; k < 4; ++k) {
    const double tau = (k + 0.5) / 4.0;
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = q_open.slerp(tau, q_close).toRotationMatrix();
    T.translation() = (1.0 - tau) * scene.T_world_cam.translation() + tau * T_world_cam_close.translation();
    const GrayImage sharp = renderer.render(scene.T_world_ugv, T, 0);
    for (std::size_t i = 0; i < mean.size(); ++i) mean[i] += 0.25 * sharp.pixels[i];
  }
  int worst_difference = 0;
  for (std::size_t i = 0; i < mean.size(); ++i) {
    worst_difference = std::max(worst_difference, static_cast<int>(std::ceil(std::abs(blurred.pixels[i] - mean[i]) - 1e-9)));
  }
  EXPECT_LE(worst_difference, 1);
  EXPECT_FALSE(blurred == renderer.render(scene.T_world_ugv, scene.T_world_cam, 0));
}

// The image-space blur (16 samples) and the sharp frame against the exact sub-frame
// reference (64 poses) of an exposure from T_open to T_close, scored as the mean absolute
// difference to it and the horizontal gradient energy each keeps.
struct BlurComparison {
  double approximation_error = 0.0;  ///< image-space blur vs reference
  double sharp_error = 0.0;          ///< sharp frame vs reference
  double approximation_energy = 0.0;
  double reference_energy = 0.0;
  double sharp_energy = 0.0;
  bool still_is_sharp = false;  ///< a camera at rest gives the sharp frame
};

BlurComparison compareImageSpaceBlur(const DeterminismScene& scene, const Eigen::Isometry3d& T_open,
                                     const Eigen::Isometry3d& T_close) {
  RenderOptions options;
  options.noise_sigma = 0.0;
  options.threads = 2;
  options.motion_blur_samples = 64;
  const Renderer reference_renderer(scene.world, scene.camera, options);
  options.motion_blur_model = MotionBlurModel::kImageSpace;
  options.motion_blur_samples = 16;
  const Renderer image_space_renderer(scene.world, scene.camera, options);
  const GrayImage reference = reference_renderer.renderBlurred(scene.T_world_ugv, T_open, T_close, 0).image;
  const GrayImage approximation = image_space_renderer.renderExposure(scene.T_world_ugv, T_open, T_close, 1.0, 0);
  const GrayImage sharp = image_space_renderer.render(scene.T_world_ugv, scene.T_world_cam, 0);
  BlurComparison result;
  result.approximation_error = test::meanAbsoluteDifference(approximation, reference);
  result.sharp_error = test::meanAbsoluteDifference(sharp, reference);
  result.approximation_energy = test::horizontalGradientEnergy(approximation);
  result.reference_energy = test::horizontalGradientEnergy(reference);
  result.sharp_energy = test::horizontalGradientEnergy(sharp);
  result.still_is_sharp =
      image_space_renderer.renderExposure(scene.T_world_ugv, scene.T_world_cam, scene.T_world_cam, 1.0, 0) == sharp;
  return result;
}

// The image-space model against the exact sub-frame reference (64 poses) for a camera
// panning 2 rad/s over a 6 ms exposure (12 mrad, 5 px of image motion at 450 px focal
// length) while it moves sideways: it must be far closer to the reference than the sharp
// image is, and take as much of the gradient energy away.
TEST(Renderer, ImageSpaceBlurApproachesTheSubFrameReference) {
  const DeterminismScene scene;
  const Eigen::Isometry3d T_open = scene.T_world_cam * Eigen::AngleAxisd(-0.006, Eigen::Vector3d::UnitY()) *
                                   Eigen::Translation3d(-0.003, 0.0, 0.0);
  const Eigen::Isometry3d T_close = scene.T_world_cam * Eigen::AngleAxisd(0.006, Eigen::Vector3d::UnitY()) *
                                    Eigen::Translation3d(0.003, 0.0, 0.0);
  const BlurComparison blur = compareImageSpaceBlur(scene, T_open, T_close);
  RecordProperty("image_space_mae", std::to_string(blur.approximation_error));
  RecordProperty("sharp_mae", std::to_string(blur.sharp_error));
  EXPECT_LT(blur.approximation_error, 0.25 * blur.sharp_error);
  EXPECT_NEAR(blur.approximation_energy, blur.reference_energy, 0.1 * blur.reference_energy);
  EXPECT_GT(blur.sharp_energy, 1.5 * blur.reference_energy);
  EXPECT_TRUE(blur.still_is_sharp);
}

// The image-space blur through a fisheye (250 px: 147° across, the corners past 90°), turning
// 20 mrad about two axes while it moves sideways: the image motion is the normalised flow
// through the lens's Jacobian. Measured: 0.21 of the sharp image's error, 21 % of the
// gradient energy lost; with the pinhole's flow (f times the normalised one, 4 times too far
// at 60° off the axis) 0.95 of it and 63 %.
TEST(Renderer, ImageSpaceBlurThroughAFisheyeApproachesTheSubFrameReference) {
  DeterminismScene scene;
  scene.camera = fisheye640(250.0);
  const Eigen::Isometry3d T_open = scene.T_world_cam * Eigen::AngleAxisd(-0.01, Eigen::Vector3d::UnitY()) *
                                   Eigen::AngleAxisd(-0.01, Eigen::Vector3d::UnitX()) * Eigen::Translation3d(-0.003, 0.0, 0.0);
  const Eigen::Isometry3d T_close = scene.T_world_cam * Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitY()) *
                                    Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitX()) * Eigen::Translation3d(0.003, 0.0, 0.0);
  const BlurComparison blur = compareImageSpaceBlur(scene, T_open, T_close);
  RecordProperty("image_space_mae", std::to_string(blur.approximation_error));
  RecordProperty("sharp_mae", std::to_string(blur.sharp_error));
  EXPECT_LT(blur.approximation_error, 0.25 * blur.sharp_error);
  EXPECT_NEAR(blur.approximation_energy, blur.reference_energy, 0.25 * blur.reference_energy);
  EXPECT_TRUE(blur.still_is_sharp);
}

// A frame's gain factor scales every grey level (below saturation), before the noise.
TEST(Renderer, GainFactorScalesTheExposure) {
  const DeterminismScene scene;
  RenderOptions options;
  options.noise_sigma = 0.0;
  const Renderer renderer(scene.world, scene.camera, options);
  const GrayImage normal = renderer.renderExposure(scene.T_world_ugv, scene.T_world_cam, scene.T_world_cam, 1.0, 0);
  const GrayImage darker = renderer.renderExposure(scene.T_world_ugv, scene.T_world_cam, scene.T_world_cam, 0.8, 0);
  double worst = 0.0;
  for (std::size_t i = 0; i < normal.pixels.size(); ++i) {
    // Both are rounded to whole grey levels: 0.8 × (g ± 0.5) ± 0.5 holds the darker one.
    worst = std::max(worst, std::abs(darker.pixels[i] - 0.8 * normal.pixels[i]));
  }
  EXPECT_LE(worst, 0.9 + 1e-9);
  EXPECT_THROW(renderer.renderExposure(scene.T_world_ugv, scene.T_world_cam, scene.T_world_cam, 0.0, 0),
               std::invalid_argument);
}

// A plain floor has no texture: without noise, its pixels take one grey level (one face,
// one shading), where the textured floor spreads over many.
TEST(Renderer, PlainSurfacesHaveNoTexture) {
  DeterminismScene scene;
  RenderOptions options;
  options.noise_sigma = 0.0;
  const auto floorLevels = [&](const RenderWorld& world) {
    const RenderBuffers buffers = Renderer(world, scene.camera, options).renderWithDepth(scene.T_world_ugv, scene.T_world_cam, 0);
    std::map<int, int> levels;
    for (int y = 0; y < buffers.image.height; ++y) {
      for (int x = 0; x < buffers.image.width; ++x) {
        if (buffers.surfaceAt(x, y) == roomSurfaceId(2, false)) ++levels[buffers.image.at(x, y)];
      }
    }
    return levels;
  };
  EXPECT_GT(floorLevels(scene.world).size(), 50U);
  scene.world.plain_surfaces = {roomSurfaceId(2, false)};
  scene.world.plain_albedo = 0.5;
  const std::map<int, int> plain = floorLevels(scene.world);
  ASSERT_EQ(plain.size(), 1U);
  EXPECT_GT(plain.begin()->second, 10000);  // the floor fills much of this view
}

// ---------------------------------------------------------------------------------------
// (e) The texture has trackable corners.

// The forward view from the paper scenario's start (0.1, 0, 0.5), yaw 0: walls, floor,
// ceiling and the wall with the hole 3.9 m ahead. With goodFeaturesToTrack's usual
// settings (quality 0.01, 5 × 5 window) and a minimum distance of 20 px, a VIO front end
// needs ≥ 150 features spread over the image: every cell of a 4 × 4 grid must hold some.
TEST(Renderer, ForwardViewHasWellSpreadCorners) {
  RenderWorld world = paperObstaclesWorld();
  const CameraSpec camera = camera640(450.0);
  RenderOptions options;
  options.threads = 2;
  const Eigen::Isometry3d T_world_cam = lookAt(Eigen::Vector3d(0.1, 0.0, 0.5), Eigen::Vector3d(1.1, 0.0, 0.5));
  const GrayImage image = Renderer(world, camera, options).render(ugvPose(1.5, 0.5, 0.0), T_world_cam, 0);
  const std::vector<Eigen::Vector2i> features = goodFeatures(image, 0.01, 20.0);
  EXPECT_GE(features.size(), 150U);
  std::map<int, int> per_cell;
  for (const Eigen::Vector2i& p : features) ++per_cell[(p.y() * 4 / image.height) * 4 + p.x() * 4 / image.width];
  EXPECT_EQ(per_cell.size(), 16U) << "cells with features: " << per_cell.size();
  RecordProperty("forward_features", static_cast<int>(features.size()));
}

// Surfaces get different patterns, and the same seed gives the same pattern: of 400
// samples on a 10 cm grid, two independent patterns agree only where two random bytes do
// (p = 1/256, ~1.6 expected), so 20 agreements would mean they are not independent. The
// tiles repeat with their period (1024 texels = 7.68 m) and nowhere else.
TEST(Texture, PatternsDifferPerSurfaceAndRepeatPerSeed) {
  const PatternAtlas atlas(1);
  const PatternAtlas atlas_again(1);
  const PatternAtlas other_seed(2);
  const SurfaceTexture a = atlas.surface(5, 0.1, 0.9);
  const SurfaceTexture b = atlas.surface(6, 0.1, 0.9);
  const double period_m = PatternAtlas::kTileTexels * PatternAtlas::kTexel_m;
  int same_ab = 0, same_seed = 0, same_shifted = 0;
  double lo = 1.0, hi = 0.0;
  for (int i = -10; i < 10; ++i) {
    for (int j = -10; j < 10; ++j) {
      const double u = 0.1 * i + 0.0013, v = 0.1 * j + 0.0007;  // off the texel edges
      const double albedo = atlas.albedoAt(a, u, v);
      EXPECT_EQ(albedo, atlas_again.albedoAt(atlas_again.surface(5, 0.1, 0.9), u, v));
      EXPECT_EQ(albedo, atlas.albedoAt(a, u + period_m, v - period_m));
      same_ab += albedo == atlas.albedoAt(b, u, v) ? 1 : 0;
      same_seed += albedo == other_seed.albedoAt(other_seed.surface(5, 0.1, 0.9), u, v) ? 1 : 0;
      same_shifted += albedo == atlas.albedoAt(a, u + 0.5 * period_m, v) ? 1 : 0;
      lo = std::min(lo, albedo), hi = std::max(hi, albedo);
    }
  }
  EXPECT_LT(same_ab, 20);
  EXPECT_LT(same_seed, 20);
  EXPECT_LT(same_shifted, 20);
  EXPECT_GE(lo, 0.1);
  EXPECT_LE(hi, 0.9);
  EXPECT_GT(hi - lo, 0.5);  // contrast across the range, not a flat surface
}

// ---------------------------------------------------------------------------------------
// (f) Invalid inputs are reported with the key.

/// The std::invalid_argument message of constructing a Renderer, or "" when none is thrown.
std::string constructionError(const RenderWorld& world, const CameraSpec& camera, const RenderOptions& options) {
  try {
    Renderer renderer(world, camera, options);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(Renderer, InvalidInputsAreReportedWithTheKey) {
  const RenderWorld world = paperObstaclesWorld();
  const CameraSpec camera = camera640(450.0);
  const RenderOptions options;
  EXPECT_EQ(constructionError(world, camera, options), "");

  CameraSpec bad_camera = camera;
  bad_camera.intrinsics.fx = 0.0;
  EXPECT_NE(constructionError(world, bad_camera, options).find("camera.intrinsics"), std::string::npos);
  bad_camera = camera;
  bad_camera.width = 0;
  EXPECT_NE(constructionError(world, bad_camera, options).find("camera.width"), std::string::npos);
  bad_camera = camera;
  bad_camera.height = -3;
  EXPECT_NE(constructionError(world, bad_camera, options).find("camera.height"), std::string::npos);

  for (const auto& [mutate, key] : std::vector<std::pair<void (*)(RenderOptions&), std::string>>{
           {[](RenderOptions& o) { o.threads = 0; }, "render.threads"},
           {[](RenderOptions& o) { o.supersampling = 0; }, "render.supersampling"},
           {[](RenderOptions& o) { o.noise_sigma = -1.0; }, "render.noise_sigma"},
           {[](RenderOptions& o) { o.gain = std::nan(""); }, "render.gain"},
           {[](RenderOptions& o) { o.motion_blur_samples = 0; }, "render.motion_blur_samples"}}) {
    RenderOptions bad = options;
    mutate(bad);
    EXPECT_NE(constructionError(world, camera, bad).find(key), std::string::npos) << key;
  }
  for (const auto& [mutate, key] : std::vector<std::pair<void (*)(RenderWorld&), std::string>>{
           {[](RenderWorld& w) { w.bounds.max.z() = w.bounds.min.z(); }, "bounds"},
           {[](RenderWorld& w) { w.obstacles[1].max.x() = 3.0; }, "obstacles[1]"},
           {[](RenderWorld& w) { w.tag.family = "tag99h1"; }, "tag.family"},
           {[](RenderWorld& w) { w.tag.id = 100000; }, "tag.id"},
           {[](RenderWorld& w) { w.tag.size_m = 0.0; }, "tag.size_m"},
           {[](RenderWorld& w) { w.tag.T_ugv_tag.linear() *= 2.0; }, "tag.T_ugv_tag"},
           {[](RenderWorld& w) { w.ugv.body_size_m.y() = -0.1; }, "ugv.body_size_m"},
           {[](RenderWorld& w) { w.light_direction_world.setZero(); }, "light_direction_world"}}) {
    RenderWorld bad = world;
    mutate(bad);
    std::string error;
    EXPECT_FALSE(bad.isValid(&error)) << key;
    EXPECT_NE(error.find(key), std::string::npos) << error;
    EXPECT_NE(constructionError(bad, camera, options).find(key), std::string::npos) << key;
  }

  // Poses must be rigid: a scaled rotation is reported, not rendered.
  const Renderer renderer(world, camera, options);
  Eigen::Isometry3d scaled = Eigen::Isometry3d::Identity();
  scaled.linear() *= 1.5;
  EXPECT_THROW(renderer.render(Eigen::Isometry3d::Identity(), scaled, 0), std::invalid_argument);
  EXPECT_THROW(renderer.render(scaled, Eigen::Isometry3d::Identity(), 0), std::invalid_argument);
  RenderWorld no_ugv = world;
  no_ugv.ugv_present = false;
  EXPECT_NO_THROW(Renderer(no_ugv, camera, options).render(scaled, Eigen::Isometry3d::Identity(), 0));
}

}  // namespace
}  // namespace quadtrack::sim
