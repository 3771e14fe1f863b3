#pragma once
// Collision of the UAV, a sphere of radius r, with the world: axis-aligned obstacle boxes
// and the bounds box, whose outside counts as occupied. Distances are exact Euclidean
// ones, signed: positive clearance is free space between the sphere's surface and the
// nearest obstacle or bound, negative is penetration depth.

#include <vector>

#include <Eigen/Core>

#include "common/axis_box.hpp"

namespace quadtrack::sim {

/// Outcome of one collision check.
struct CollisionResult {
  double clearance_m = 0.0;  ///< signed distance from the sphere's surface to the nearest obstacle or bound
  bool collision = false;    ///< the sphere overlaps an obstacle or leaves the bounds (clearance < 0)
  int nearest_obstacle = -1;  ///< index into the obstacles of the nearest one; −1 when the bounds are nearest
};

/// Signed distance from p to the closed box: Euclidean outside, minus the depth inside.
double signedDistanceToBox(const common::AxisBox& box, const Eigen::Vector3d& p);

/// Signed distance from p to the outside of the bounds: the distance to the nearest face
/// inside, minus the Euclidean distance to the box outside.
double signedDistanceInsideBounds(const common::AxisBox& bounds, const Eigen::Vector3d& p);

/// Checks the sphere at center_world of radius_m against the obstacles and the bounds. A
/// non-finite centre or radius counts as a collision with clearance −∞.
CollisionResult checkSphereCollision(const Eigen::Vector3d& center_world, double radius_m,
                                     const std::vector<common::AxisBox>& obstacles_world,
                                     const common::AxisBox& bounds_world);

}  // namespace quadtrack::sim
