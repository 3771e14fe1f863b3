#pragma once
// Axis-aligned boxes in world coordinates: obstacles, map bounds and corridor cubes.

#include <Eigen/Core>

namespace quadtrack::common {

/// Closed axis-aligned box [min, max] in metres; valid when min <= max on every axis.
struct AxisBox {
  Eigen::Vector3d min = Eigen::Vector3d::Zero();
  Eigen::Vector3d max = Eigen::Vector3d::Zero();

  /// True when min <= max on every axis and all coordinates are finite.
  bool isValid() const { return min.allFinite() && max.allFinite() && (min.array() <= max.array()).all(); }
  /// Edge lengths (max - min).
  Eigen::Vector3d size() const { return max - min; }
  /// Centre point.
  Eigen::Vector3d center() const { return 0.5 * (min + max); }
  /// True when p lies in the closed box, enlarged by tolerance on every side.
  bool contains(const Eigen::Vector3d& p, double tolerance = 0.0) const {
    return (p.array() >= min.array() - tolerance).all() && (p.array() <= max.array() + tolerance).all();
  }
  /// True when other lies entirely inside this box (closed, with tolerance).
  bool contains(const AxisBox& other, double tolerance = 0.0) const {
    return contains(other.min, tolerance) && contains(other.max, tolerance);
  }
  /// Intersection; check isValid() on the result to know whether it is non-empty.
  AxisBox intersection(const AxisBox& other) const { return {min.cwiseMax(other.min), max.cwiseMin(other.max)}; }
  /// Euclidean distance from p to the box (0 inside).
  double distanceTo(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d gap = (min - p).cwiseMax(p - max).cwiseMax(0.0);
    return gap.norm();
  }
};

}  // namespace quadtrack::common
