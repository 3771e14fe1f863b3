#pragma once
// Triangulation of one stereo match from its two undistorted normalised rays, for the back
// end's inverse-depth initialisation: the midpoint of the shortest segment between the rays.

#include <optional>

#include <Eigen/Geometry>

namespace quadtrack::vio {

/// Default smallest angle between the two rays, rad: below it the depth is dominated by
/// pixel noise (1e-3 rad is 0.46 px of disparity at f = 460 px, 110 m with a 0.11 m baseline).
inline constexpr double kDefaultMinParallaxRad = 1e-3;

/// The point p_left (left camera frame) nearest both rays left: (xy_left_norm, 1)·s and
/// right: T_left_right·((xy_right_norm, 1)·s). nullopt when the rays are closer to parallel
/// than min_parallax_rad or when the point lies behind either camera.
std::optional<Eigen::Vector3d> triangulateStereo(const Eigen::Vector2d& xy_left_norm, const Eigen::Vector2d& xy_right_norm,
                                                 const Eigen::Isometry3d& T_left_right,
                                                 double min_parallax_rad = kDefaultMinParallaxRad);

}  // namespace quadtrack::vio
