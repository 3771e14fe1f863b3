#pragma once
// The pinhole camera with radial-tangential (plumb-bob, EuRoC "radtan") distortion shared by
// tag pose estimation and the VIO: camera optical frame (z forward, x right, y down).

#include <optional>
#include <string>

#include <Eigen/Core>

namespace quadtrack::common {

/// Intrinsics fx, fy, cx, cy (px) and distortion k1, k2 (radial), p1, p2 (tangential).
struct PinholeCamera {
  double fx = 0.0;
  double fy = 0.0;
  double cx = 0.0;
  double cy = 0.0;
  double k1 = 0.0;
  double k2 = 0.0;
  double p1 = 0.0;
  double p2 = 0.0;

  /// False, with the reason, for non-finite values or focal lengths <= 0.
  bool isValid(std::string* error) const;
  /// True when all distortion coefficients are zero.
  bool hasDistortion() const { return k1 != 0.0 || k2 != 0.0 || p1 != 0.0 || p2 != 0.0; }

  /// Distorted normalised coordinates of undistorted ones (x/z, y/z).
  Eigen::Vector2d distort(const Eigen::Vector2d& xy_undistorted) const;
  /// Pixel of a point in the camera frame; nullopt when it is not in front (z <= 0).
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& p_cam) const;
  /// Undistorted normalised coordinates of a pixel, by Gauss-Newton on distort();
  /// nullopt when the iteration does not converge to `tolerance` (normalised units).
  std::optional<Eigen::Vector2d> undistortPixel(const Eigen::Vector2d& uv_px, double tolerance = 1e-12) const;
};

}  // namespace quadtrack::common
