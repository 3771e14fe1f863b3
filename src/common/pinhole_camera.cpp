#include "common/pinhole_camera.hpp"

#include <cmath>

#include <Eigen/LU>

#include "common/validation.hpp"

namespace quadtrack::common {

bool PinholeCamera::isValid(std::string* error) const {
  const Eigen::Matrix<double, 8, 1> values = (Eigen::Matrix<double, 8, 1>() << fx, fy, cx, cy, k1, k2, p1, p2).finished();
  if (!values.allFinite()) return reportInvalid(error, "camera intrinsics and distortion must be finite");
  if (!(fx > 0.0) || !(fy > 0.0)) return reportInvalid(error, "camera focal lengths fx, fy must be > 0");
  return true;
}

Eigen::Vector2d PinholeCamera::distort(const Eigen::Vector2d& xy) const {
  const double x = xy.x();
  const double y = xy.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + k1 * r2 + k2 * r2 * r2;
  return {x * radial + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x),
          y * radial + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y};
}

std::optional<Eigen::Vector2d> PinholeCamera::project(const Eigen::Vector3d& p_cam) const {
  if (!(p_cam.z() > 0.0)) return std::nullopt;
  const Eigen::Vector2d xy = distort(p_cam.head<2>() / p_cam.z());
  return Eigen::Vector2d(fx * xy.x() + cx, fy * xy.y() + cy);
}

std::optional<Eigen::Vector2d> PinholeCamera::undistortPixel(const Eigen::Vector2d& uv_px, double tolerance) const {
  const Eigen::Vector2d target((uv_px.x() - cx) / fx, (uv_px.y() - cy) / fy);
  if (!target.allFinite()) return std::nullopt;
  if (!hasDistortion()) return target;
  // Gauss-Newton on distort(xy) = target, from xy = target; the Jacobian is analytic. The
  // fixed-point iteration often used instead diverges for strong barrel distortion.
  Eigen::Vector2d xy = target;
  constexpr int kMaxIterations = 50;
  for (int iteration = 0; iteration < kMaxIterations; ++iteration) {
    const Eigen::Vector2d residual = distort(xy) - target;
    if (residual.norm() <= tolerance) return xy;
    const double x = xy.x();
    const double y = xy.y();
    const double r2 = x * x + y * y;
    const double radial = 1.0 + k1 * r2 + k2 * r2 * r2;
    const double d_radial = 2.0 * k1 + 4.0 * k2 * r2;  // ∂radial/∂x = d_radial·x
    Eigen::Matrix2d J;
    J << radial + d_radial * x * x + 2.0 * p1 * y + 6.0 * p2 * x, d_radial * x * y + 2.0 * p1 * x + 2.0 * p2 * y,
        d_radial * x * y + 2.0 * p1 * x + 2.0 * p2 * y, radial + d_radial * y * y + 6.0 * p1 * y + 2.0 * p2 * x;
    const double determinant = J.determinant();
    if (!(std::abs(determinant) > 1e-12)) return std::nullopt;
    xy -= J.inverse() * residual;
    if (!xy.allFinite()) return std::nullopt;
  }
  return std::nullopt;
}

}  // namespace quadtrack::common
