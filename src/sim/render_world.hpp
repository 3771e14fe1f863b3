#pragma once
// What the camera renderer sees: a room (the scenario's bounds, seen from inside), the
// static obstacle boxes, and the UGV with its AprilTag. Appearance only; the UGV's pose is
// not part of the world but passed with each frame.

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "common/axis_box.hpp"

namespace quadtrack::sim {

/// True for a finite transform whose linear part is a rotation (orthonormal, det +1, to 1e-9).
bool isRigidTransform(const Eigen::Isometry3d& T);

/// The tag lying flat on the UGV's top, centre `height_m` above the UGV origin (on the ground),
/// printed top edge towards the UGV's front: tag x = -y_ugv, y = -x_ugv, z = -z_ugv (the same
/// mount as target::flatTagMount, so that the renderer and the tag measurement agree).
Eigen::Isometry3d flatTagOnUgv(double height_m);

/// The UGV's body: a box in the UGV frame (x forward, z up, origin on the ground under its centre).
struct UgvAppearance {
  /// Edge lengths along x (length), y (width) and z (height), m; the box spans
  /// [-x/2, x/2] × [-y/2, y/2] × [0, z] in the UGV frame.
  Eigen::Vector3d body_size_m = Eigen::Vector3d(0.45, 0.35, 0.2);
  double albedo_min = 0.08;  ///< darkest reflectance of the body's texture, [0, 1]
  double albedo_max = 0.30;  ///< brightest, a dark body against which the tag's white border stands out
};

/// The AprilTag on the UGV, drawn from the family's real code bits.
struct TagAppearance {
  std::string family = "tag36h11";
  int id = 0;
  double size_m = 0.218;  ///< edge of the black square (apriltag's tag size), m
  /// Tag frame (x right, y down as printed, z into the tag) in the UGV frame; the default
  /// lies on the top of the default body.
  Eigen::Isometry3d T_ugv_tag = flatTagOnUgv(0.2);
  double black_albedo = 0.04;  ///< reflectance of the printed black cells
  double white_albedo = 0.90;  ///< reflectance of the white cells and border
};

/// The scene, in world ENU coordinates (m).
struct RenderWorld {
  /// The room: floor at min.z, ceiling at max.z, walls at the x and y sides; seen from inside.
  common::AxisBox bounds{Eigen::Vector3d(-1.0, -3.5, 0.0), Eigen::Vector3d(10.0, 3.5, 2.5)};
  std::vector<common::AxisBox> obstacles;  ///< static boxes (the pre-built map)
  std::uint64_t texture_seed = 1;          ///< every surface's pattern derives from it
  double albedo_min = 0.12;                ///< darkest reflectance of room and obstacle textures
  double albedo_max = 0.95;                ///< brightest
  /// Surfaces drawn plain, without texture, at plain_albedo (a low-texture scene: a bare
  /// floor, a white wall); ids as in the renderer's id buffer (roomSurfaceId, obstacleSurfaceId).
  std::vector<std::uint32_t> plain_surfaces;
  double plain_albedo = 0.8;

  bool ugv_present = true;  ///< false: render the room alone (the per-frame UGV pose is ignored)
  UgvAppearance ugv;
  TagAppearance tag;

  /// Direction towards the (directional) light, world; need not be unit length.
  Eigen::Vector3d light_direction_world = Eigen::Vector3d(0.35, 0.25, 0.9);
  /// Fraction of light every face receives regardless of its orientation, [0, 1]; the rest
  /// is Lambertian in the light direction, so that faces of different orientation differ.
  double ambient = 0.35;

  /// False, with a message naming the key, for empty or non-finite boxes, sizes or albedos
  /// out of range, an unknown tag family or id, a non-rigid tag mount or a zero light direction.
  bool isValid(std::string* error) const;
};

}  // namespace quadtrack::sim
