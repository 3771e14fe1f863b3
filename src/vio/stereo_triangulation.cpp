#include "vio/stereo_triangulation.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/LU>

namespace quadtrack::vio {

std::optional<Eigen::Vector3d> triangulateStereo(const Eigen::Vector2d& xy_left_norm, const Eigen::Vector2d& xy_right_norm,
                                                 const Eigen::Isometry3d& T_left_right, double min_parallax_rad) {
  const Eigen::Vector3d ray_left = xy_left_norm.homogeneous();
  const Eigen::Vector3d ray_right = T_left_right.linear() * xy_right_norm.homogeneous();  // in the left frame
  const Eigen::Vector3d origin_right = T_left_right.translation();
  if (!ray_left.allFinite() || !ray_right.allFinite() || !origin_right.allFinite()) return std::nullopt;
  // Depths along the rays, s_left·ray_left ≈ origin_right + s_right·ray_right, by least squares:
  // the normal equations of the 3×2 system, whose determinant is |l|²|r|²·sin²(parallax).
  const double ll = ray_left.squaredNorm();
  const double rr = ray_right.squaredNorm();
  const double lr = ray_left.dot(ray_right);
  const double determinant = ll * rr - lr * lr;
  const double sin_parallax = std::sqrt(std::max(determinant, 0.0) / (ll * rr));
  if (!(sin_parallax >= std::sin(min_parallax_rad)) || !(determinant > 0.0)) return std::nullopt;
  const double b_left = ray_left.dot(origin_right);
  const double b_right = ray_right.dot(origin_right);
  const double s_left = (rr * b_left - lr * b_right) / determinant;
  const double s_right = (lr * b_left - ll * b_right) / determinant;
  // Both depths must be positive: ray_left has z = 1, and ray_right's depth in the right
  // camera is s_right since its direction there is (xy_right_norm, 1).
  if (!(s_left > 0.0) || !(s_right > 0.0)) return std::nullopt;
  return 0.5 * (s_left * ray_left + origin_right + s_right * ray_right);
}

}  // namespace quadtrack::vio
