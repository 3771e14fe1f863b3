#include "sim/collision.hpp"

#include <cmath>
#include <limits>

namespace quadtrack::sim {

double signedDistanceToBox(const common::AxisBox& box, const Eigen::Vector3d& p) {
  if (!box.contains(p)) return box.distanceTo(p);
  // Inside: the nearest face is the smallest of the six face distances.
  const Eigen::Vector3d to_min = p - box.min;
  const Eigen::Vector3d to_max = box.max - p;
  return -to_min.cwiseMin(to_max).minCoeff();
}

double signedDistanceInsideBounds(const common::AxisBox& bounds, const Eigen::Vector3d& p) {
  return -signedDistanceToBox(bounds, p);
}

CollisionResult checkSphereCollision(const Eigen::Vector3d& center_world, double radius_m,
                                     const std::vector<common::AxisBox>& obstacles_world,
                                     const common::AxisBox& bounds_world) {
  CollisionResult result;
  if (!center_world.allFinite() || !std::isfinite(radius_m)) {
    result.clearance_m = -std::numeric_limits<double>::infinity();
    result.collision = true;
    return result;
  }
  double nearest_m = signedDistanceInsideBounds(bounds_world, center_world);
  for (std::size_t i = 0; i < obstacles_world.size(); ++i) {
    const double d = signedDistanceToBox(obstacles_world[i], center_world);
    if (d < nearest_m) {
      nearest_m = d;
      result.nearest_obstacle = static_cast<int>(i);
    }
  }
  result.clearance_m = nearest_m - radius_m;
  result.collision = result.clearance_m < 0.0;
  return result;
}

}  // namespace quadtrack::sim
