#pragma once
// The pinhole camera shared by tag pose estimation, the VIO and the renderer: camera optical
// frame (z forward, x right, y down), with one of two lens distortion models:
//  - radial-tangential (plumb-bob, EuRoC's "radial-tangential", Kalibr's "radtan"), on the
//    normalised coordinates (x/z, y/z) = (x, y), r² = x² + y²:
//      x_d = x (1 + k1 r² + k2 r⁴) + 2 p1 x y + p2 (r² + 2 x²), and y_d likewise;
//  - equidistant (Kannala-Brandt, OpenCV's fisheye, Kalibr's "equidistant"), on the angle
//    θ = atan(r) of the ray from the optical axis:
//      θ_d = θ (1 + k1 θ² + k2 θ⁴ + k3 θ⁶ + k4 θ⁸),  (x_d, y_d) = (θ_d / r) (x, y).
// The pixel is (fx x_d + cx, fy y_d + cy) in both.

#include <optional>
#include <string>

#include <Eigen/Core>

namespace quadtrack::common {

/// Which lens distortion a PinholeCamera applies to its normalised coordinates.
enum class DistortionModel {
  kRadialTangential,  ///< k1, k2 radial on r², p1, p2 tangential (k3, k4 unused, 0)
  kEquidistant,       ///< k1..k4 on θ (p1, p2 unused, 0)
};

/// The name used in EuRoC's sensor.yaml: "radial-tangential" or "equidistant".
const char* distortionModelName(DistortionModel model);

/// Intrinsics fx, fy, cx, cy (px) and the distortion coefficients of `distortion_model`.
struct PinholeCamera {
  double fx = 0.0;
  double fy = 0.0;
  double cx = 0.0;
  double cy = 0.0;
  double k1 = 0.0;
  double k2 = 0.0;
  double p1 = 0.0;  ///< radial-tangential only
  double p2 = 0.0;  ///< radial-tangential only
  DistortionModel distortion_model = DistortionModel::kRadialTangential;
  double k3 = 0.0;  ///< equidistant only
  double k4 = 0.0;  ///< equidistant only

  /// False, with the reason naming the field, for non-finite values, focal lengths <= 0 or
  /// a coefficient the model does not have (p1, p2 of equidistant, k3, k4 of radtan) not 0.
  bool isValid(std::string* error) const;
  /// False for an ideal pinhole (radial-tangential with all coefficients 0). Equidistant is
  /// always a distortion: even with k1..k4 = 0 its image radius f·θ is not the pinhole's f·tan θ.
  bool hasDistortion() const;

  /// Distorted normalised coordinates (x_d, y_d) of undistorted ones (x/z, y/z).
  Eigen::Vector2d distort(const Eigen::Vector2d& xy_undistorted) const;
  /// ∂distort/∂xy at undistorted normalised coordinates xy: how a small motion of a ray maps
  /// into the distorted image (the pixel motion is diag(fx, fy) times it).
  Eigen::Matrix2d distortJacobian(const Eigen::Vector2d& xy_undistorted) const;
  /// Pixel of a point in the camera frame; nullopt when it is not in front (z <= 0).
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& p_cam) const;
  /// Undistorted normalised coordinates of a pixel; nullopt when the iteration does not
  /// converge to `tolerance` (distorted normalised units) or, equidistant, when the pixel's
  /// ray is not in front of the camera (θ outside [0, π/2)) or the model folds over there.
  std::optional<Eigen::Vector2d> undistortPixel(const Eigen::Vector2d& uv_px, double tolerance = 1e-12) const;

 private:
  std::optional<Eigen::Vector2d> undistortRadialTangential(const Eigen::Vector2d& xy_distorted, double tolerance) const;
  std::optional<Eigen::Vector2d> undistortEquidistant(const Eigen::Vector2d& xy_distorted, double tolerance) const;
};

}  // namespace quadtrack::common
