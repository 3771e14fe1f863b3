#pragma once
// The pre-built planning map: a uniform voxel grid over the world bounds with one byte per
// voxel, holding the obstacles and their inflation by the UAV radius (configuration space).

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "common/axis_box.hpp"

namespace quadtrack::map {

/// Integer voxel coordinates (x, y, z); voxel i spans [origin + i·res, origin + (i+1)·res].
using VoxelIndex = Eigen::Vector3i;

/// Occupancy grid over axis-aligned world bounds.
///
/// Two layers: *occupied* voxels overlap an obstacle (or reach outside the bounds);
/// *blocked* voxels are those a UAV sphere of the inflation radius may not have its centre
/// in. A voxel is blocked when any point of its cube is closer than the radius to an
/// obstacle or to the outside of the bounds. Testing the whole cube rather than only its
/// centre means every free voxel is safe everywhere inside, so boxes made of free voxels
/// (the flight corridor) are collision-free as continuous regions, not just at voxel centres.
class VoxelGrid {
 public:
  /// An all-free grid; the last voxel of an axis may reach past bounds.max (it is then
  /// occupied). Throws std::invalid_argument for invalid bounds or resolution.
  VoxelGrid(const common::AxisBox& bounds, double resolution);

  /// Adds a box obstacle (exact geometry is kept for inflation); parts outside are clipped.
  void addBox(const common::AxisBox& box_world);
  /// Adds point obstacles (a point occupies the voxel containing it); returns how many fell
  /// inside the grid.
  std::size_t addPoints(const std::vector<Eigen::Vector3d>& points_world);
  /// Recomputes the blocked layer for a UAV of this radius (m, ≥ 0) from all obstacles added.
  void inflate(double radius);

  /// True when the voxel is inside the grid and not blocked: the UAV centre may be there.
  bool isFree(const VoxelIndex& index) const { return contains(index) && (cells_[linearIndex(index)] & kBlocked) == 0; }
  /// Same as isFree for a linear index known to be inside the grid (the search hot path).
  bool isFreeLinear(std::size_t linear) const { return (cells_[linear] & kBlocked) == 0; }
  /// True when the voxel overlaps an obstacle; voxels outside the grid count as occupied.
  bool isOccupied(const VoxelIndex& index) const {
    return !contains(index) || (cells_[linearIndex(index)] & kOccupied) != 0;
  }
  /// True when the voxel and all 26 of its neighbours are inside the grid and free: every
  /// step from it is open (jump-point search scans through such voxels without stopping).
  bool isClearLinear(std::size_t linear) const { return (cells_[linear] & kClear) != 0; }
  /// True when every voxel of the inclusive index range [lo, hi] is free.
  bool isRangeFree(const VoxelIndex& lo, const VoxelIndex& hi) const;

  /// True when the index lies inside the grid.
  bool contains(const VoxelIndex& index) const {
    return (index.array() >= 0).all() && (index.array() < dims_.array()).all();
  }
  /// The voxel containing p_world, or nullopt when p_world is outside the grid.
  std::optional<VoxelIndex> indexOf(const Eigen::Vector3d& p_world) const;
  /// The voxel containing p_world, unchecked (may be outside the grid).
  VoxelIndex worldToIndex(const Eigen::Vector3d& p_world) const;
  /// Centre of a voxel in world coordinates.
  Eigen::Vector3d voxelCenter(const VoxelIndex& index) const {
    return origin_ + (index.cast<double>().array() + 0.5).matrix() * resolution_;
  }
  /// The world box covered by the inclusive voxel range [lo, hi].
  common::AxisBox rangeBox(const VoxelIndex& lo, const VoxelIndex& hi) const;
  /// The nearest free voxel, by distance between voxel centres, within max_distance metres
  /// (rounded down to whole voxels), or nullopt.
  std::optional<VoxelIndex> nearestFree(const VoxelIndex& index, double max_distance) const;
  /// The same among the free voxels that `accept` also takes (e.g. those that see a target).
  std::optional<VoxelIndex> nearestFreeWhere(const VoxelIndex& index, double max_distance,
                                             const std::function<bool(const VoxelIndex&)>& accept) const;

  /// Row-major linear index, x fastest.
  std::size_t linearIndex(const VoxelIndex& index) const {
    return static_cast<std::size_t>(index.x()) +
           static_cast<std::size_t>(dims_.x()) *
               (static_cast<std::size_t>(index.y()) + static_cast<std::size_t>(dims_.y()) * static_cast<std::size_t>(index.z()));
  }
  /// Inverse of linearIndex. Inline and in 32 bits when the index fits (the A* search
  /// calls it per expansion): two 32-bit divisions instead of three 64-bit ones.
  VoxelIndex fromLinear(std::size_t linear) const {
    if (linear > UINT32_MAX) return fromLinearWide(linear);
    const auto index = static_cast<std::uint32_t>(linear);
    const auto nx = static_cast<std::uint32_t>(dims_.x());
    const auto ny = static_cast<std::uint32_t>(dims_.y());
    const std::uint32_t row = index / nx;  // y + ny·z
    return VoxelIndex(static_cast<int>(index - row * nx), static_cast<int>(row % ny), static_cast<int>(row / ny));
  }

  const Eigen::Vector3i& dims() const { return dims_; }
  std::size_t voxelCount() const { return cells_.size(); }
  double resolution() const { return resolution_; }
  const common::AxisBox& bounds() const { return bounds_; }
  double inflationRadius() const { return radius_; }
  /// Numbers of occupied and blocked voxels (for summaries and tests).
  std::size_t occupiedCount() const;
  std::size_t blockedCount() const;

 private:
  VoxelIndex fromLinearWide(std::size_t linear) const;  // fromLinear beyond 32 bits

  static constexpr std::uint8_t kOccupied = 1;
  static constexpr std::uint8_t kBlocked = 2;
  static constexpr std::uint8_t kClear = 4;
  static constexpr std::uint8_t kPointVoxel = 8;  // holds a point obstacle (inflated as its whole cube)

  void blockAroundBox(const common::AxisBox& box_world, double radius);
  void blockNearBounds(double radius);
  void blockAroundPointVoxels(double radius);
  /// Recomputes the clear flag of the voxels in the inclusive range [lo, hi] (clamped).
  void refreshClear(const VoxelIndex& lo, const VoxelIndex& hi);
  /// Inclusive, clamped index range of the voxels that touch [min, max].
  std::pair<VoxelIndex, VoxelIndex> clampedRange(const Eigen::Vector3d& min, const Eigen::Vector3d& max) const;

  common::AxisBox bounds_;
  double resolution_;
  Eigen::Vector3d origin_;
  Eigen::Vector3i dims_;
  double radius_ = 0.0;
  std::vector<std::uint8_t> cells_;
  std::vector<common::AxisBox> boxes_;
  std::vector<std::size_t> point_voxels_;
};

}  // namespace quadtrack::map
