#include "map/voxel_grid.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>

namespace quadtrack::map {
namespace {

// Geometric tolerance, m: a face exactly on a voxel boundary, or a clearance of exactly the
// radius, must not flip a voxel because of rounding in origin + i·resolution.
constexpr double kEpsilon = 1e-9;
// The grid uses int indices and one byte per voxel.
constexpr double kMaxVoxels = 2.0e9;

// Squared distance from voxel cell [cell_min, cell_min + res] to the interval [lo, hi].
double squaredGap(double cell_min, double resolution, double lo, double hi) {
  const double gap = std::max({0.0, lo - (cell_min + resolution), cell_min - hi});
  return gap * gap;
}

}  // namespace

VoxelGrid::VoxelGrid(const common::AxisBox& bounds, double resolution)
    : bounds_(bounds), resolution_(resolution), origin_(bounds.min) {
  if (!bounds.isValid() || (bounds.size().array() <= 0.0).any()) {
    throw std::invalid_argument("VoxelGrid: bounds must be finite with min < max on every axis");
  }
  if (!std::isfinite(resolution) || resolution <= 0.0) {
    throw std::invalid_argument("VoxelGrid: resolution must be a finite number greater than 0");
  }
  const Eigen::Vector3d cells = (bounds.size() / resolution).array() - 1e-6;
  if (cells.maxCoeff() > 1e9 || (cells.array().ceil() + 1.0).prod() > kMaxVoxels) {
    throw std::invalid_argument("VoxelGrid: bounds / resolution give more than 2e9 voxels");
  }
  dims_ = cells.array().ceil().max(1.0).cast<int>();
  cells_.assign(static_cast<std::size_t>(dims_.prod()), 0);

  // A last voxel that reaches past bounds.max holds space outside the world: occupied.
  for (std::size_t linear = 0; linear < cells_.size(); ++linear) {
    const Eigen::Vector3d cell_max = voxelCenter(fromLinear(linear)).array() + 0.5 * resolution_;
    if ((cell_max.array() > bounds_.max.array() + kEpsilon).any()) cells_[linear] = kOccupied | kBlocked;
  }
  refreshClear(VoxelIndex::Zero(), dims_ - VoxelIndex::Ones());
}

std::pair<VoxelIndex, VoxelIndex> VoxelGrid::clampedRange(const Eigen::Vector3d& min, const Eigen::Vector3d& max) const {
  const Eigen::Array3d lo = ((min - origin_) / resolution_).array().floor();
  const Eigen::Array3d hi = ((max - origin_) / resolution_).array().floor();
  const Eigen::Array3d top = (dims_.array() - 1).cast<double>();
  // Clamp in double first: a far-away box must not overflow the int conversion.
  return {lo.max(0.0).min(top).cast<int>().matrix(), hi.max(-1.0).min(top).cast<int>().matrix()};
}

void VoxelGrid::addBox(const common::AxisBox& box_world) {
  if (!box_world.isValid()) throw std::invalid_argument("VoxelGrid::addBox: box must be finite with min <= max");
  boxes_.push_back(box_world);
  const auto [lo, hi] = clampedRange(box_world.min, box_world.max);
  for (int z = lo.z(); z <= hi.z(); ++z) {
    for (int y = lo.y(); y <= hi.y(); ++y) {
      for (int x = lo.x(); x <= hi.x(); ++x) {
        const VoxelIndex index(x, y, z);
        const Eigen::Vector3d cell_min = voxelCenter(index).array() - 0.5 * resolution_;
        const Eigen::Vector3d cell_max = cell_min.array() + resolution_;
        // Occupied only when the overlap has volume: a box face on a voxel boundary does
        // not occupy the neighbouring voxel (it still blocks it through inflation).
        const bool overlaps = (cell_max.array() > box_world.min.array() + kEpsilon).all() &&
                              (cell_min.array() < box_world.max.array() - kEpsilon).all();
        if (overlaps) cells_[linearIndex(index)] |= kOccupied | kBlocked;
      }
    }
  }
  blockAroundBox(box_world, radius_);
  // Clear flags change up to one voxel beyond the newly blocked ones.
  const auto [touched_lo, touched_hi] = clampedRange(box_world.min.array() - radius_, box_world.max.array() + radius_);
  refreshClear(touched_lo - VoxelIndex::Ones(), touched_hi + VoxelIndex::Ones());
}

std::size_t VoxelGrid::addPoints(const std::vector<Eigen::Vector3d>& points_world) {
  std::size_t inside = 0;
  for (const Eigen::Vector3d& p_world : points_world) {
    const std::optional<VoxelIndex> index = indexOf(p_world);
    if (!index) continue;
    ++inside;
    const std::size_t linear = linearIndex(*index);
    // Deduplicate on the point flag, not on occupancy: a voxel a box already occupies
    // may hold a point anywhere inside, and the point still needs its own inflation.
    if ((cells_[linear] & kPointVoxel) == 0) point_voxels_.push_back(linear);
    cells_[linear] |= kOccupied | kBlocked | kPointVoxel;
  }
  blockAroundPointVoxels(radius_);
  refreshClear(VoxelIndex::Zero(), dims_ - VoxelIndex::Ones());
  return inside;
}

void VoxelGrid::inflate(double radius) {
  if (!std::isfinite(radius) || radius < 0.0) throw std::invalid_argument("VoxelGrid::inflate: radius must be >= 0");
  radius_ = radius;
  for (std::uint8_t& cell : cells_) {
    cell = static_cast<std::uint8_t>((cell & (kOccupied | kPointVoxel)) | ((cell & kOccupied) != 0 ? kBlocked : 0));
  }
  blockNearBounds(radius);
  for (const common::AxisBox& box : boxes_) blockAroundBox(box, radius);
  blockAroundPointVoxels(radius);
  refreshClear(VoxelIndex::Zero(), dims_ - VoxelIndex::Ones());
}

void VoxelGrid::refreshClear(const VoxelIndex& lo, const VoxelIndex& hi) {
  const VoxelIndex from = lo.cwiseMax(VoxelIndex::Zero());
  const VoxelIndex to = hi.cwiseMin(dims_ - VoxelIndex::Ones());
  if ((to.array() < from.array()).any()) return;
  // Clear = free over the 3×3×3 block: an AND filter of width 3, separable into one pass
  // per axis, over the range grown by one voxel (outside the grid counts as blocked).
  const VoxelIndex origin = from - VoxelIndex::Ones();
  const Eigen::Vector3i size = (to - from).array() + 3;
  const auto at = [&size](int x, int y, int z) {
    return static_cast<std::size_t>(x) +
           static_cast<std::size_t>(size.x()) * (static_cast<std::size_t>(y) + static_cast<std::size_t>(size.y()) * z);
  };
  std::vector<std::uint8_t> free(static_cast<std::size_t>(size.prod()));
  for (int z = 0; z < size.z(); ++z) {
    for (int y = 0; y < size.y(); ++y) {
      for (int x = 0; x < size.x(); ++x) free[at(x, y, z)] = isFree(origin + VoxelIndex(x, y, z)) ? 1 : 0;
    }
  }
  std::vector<std::uint8_t> next(free.size(), 0);
  for (int axis = 0; axis < 3; ++axis) {
    const VoxelIndex step = VoxelIndex::Unit(axis);
    for (int z = 0; z < size.z(); ++z) {
      for (int y = 0; y < size.y(); ++y) {
        for (int x = 0; x < size.x(); ++x) {
          const VoxelIndex v(x, y, z);
          const VoxelIndex before = v - step;
          const VoxelIndex after = v + step;
          const bool inside = before[axis] >= 0 && after[axis] < size[axis];
          next[at(x, y, z)] = inside ? (free[at(before.x(), before.y(), before.z())] & free[at(x, y, z)] &
                                        free[at(after.x(), after.y(), after.z())])
                                     : 0;
        }
      }
    }
    free.swap(next);
  }
  for (int z = from.z(); z <= to.z(); ++z) {
    for (int y = from.y(); y <= to.y(); ++y) {
      std::size_t linear = linearIndex(VoxelIndex(from.x(), y, z));
      for (int x = from.x(); x <= to.x(); ++x, ++linear) {
        const VoxelIndex local = VoxelIndex(x, y, z) - origin;
        const bool clear = free[at(local.x(), local.y(), local.z())] != 0;
        cells_[linear] = static_cast<std::uint8_t>(clear ? (cells_[linear] | kClear) : (cells_[linear] & ~kClear));
      }
    }
  }
}

void VoxelGrid::blockAroundBox(const common::AxisBox& box_world, double radius) {
  const double limit = radius - kEpsilon;
  if (limit <= 0.0) return;
  const auto [lo, hi] = clampedRange(box_world.min.array() - radius, box_world.max.array() + radius);
  if ((hi.array() < lo.array()).any()) return;
  // The squared distance from a cell to a box separates into per-axis gaps.
  std::array<std::vector<double>, 3> gap2;
  for (int axis = 0; axis < 3; ++axis) {
    for (int i = lo[axis]; i <= hi[axis]; ++i) {
      const double cell_min = origin_[axis] + i * resolution_;
      gap2[axis].push_back(squaredGap(cell_min, resolution_, box_world.min[axis], box_world.max[axis]));
    }
  }
  const double limit2 = limit * limit;
  for (int z = lo.z(); z <= hi.z(); ++z) {
    for (int y = lo.y(); y <= hi.y(); ++y) {
      const double yz = gap2[1][y - lo.y()] + gap2[2][z - lo.z()];
      if (yz >= limit2) continue;
      std::size_t linear = linearIndex(VoxelIndex(lo.x(), y, z));
      for (int x = lo.x(); x <= hi.x(); ++x, ++linear) {
        if (gap2[0][x - lo.x()] + yz < limit2) cells_[linear] |= kBlocked;
      }
    }
  }
}

void VoxelGrid::blockNearBounds(double radius) {
  const double limit = radius - kEpsilon;
  // Per axis, which layers of voxels come closer than the radius to a bounds face.
  std::array<std::vector<bool>, 3> near_face;
  for (int axis = 0; axis < 3; ++axis) {
    for (int i = 0; i < dims_[axis]; ++i) {
      const double cell_min = origin_[axis] + i * resolution_;
      const double clearance = std::min(cell_min - bounds_.min[axis], bounds_.max[axis] - (cell_min + resolution_));
      near_face[axis].push_back(clearance < limit);
    }
  }
  std::size_t linear = 0;
  for (int z = 0; z < dims_.z(); ++z) {
    for (int y = 0; y < dims_.y(); ++y) {
      const bool yz = near_face[1][static_cast<std::size_t>(y)] || near_face[2][static_cast<std::size_t>(z)];
      for (int x = 0; x < dims_.x(); ++x, ++linear) {
        if (yz || near_face[0][static_cast<std::size_t>(x)]) cells_[linear] |= kBlocked;
      }
    }
  }
}

void VoxelGrid::blockAroundPointVoxels(double radius) {
  const double limit = radius - kEpsilon;
  if (limit <= 0.0 || point_voxels_.empty()) return;
  // A point obstacle is taken as its whole voxel (its position inside is not kept), so the
  // kernel holds the offsets whose cell comes closer than the radius to the centre cell.
  const int reach = static_cast<int>(std::ceil(radius / resolution_)) + 1;
  std::vector<VoxelIndex> kernel;
  for (int dz = -reach; dz <= reach; ++dz) {
    for (int dy = -reach; dy <= reach; ++dy) {
      for (int dx = -reach; dx <= reach; ++dx) {
        const Eigen::Array3d gap = (Eigen::Array3d(std::abs(dx), std::abs(dy), std::abs(dz)) - 1.0).max(0.0) * resolution_;
        if (gap.matrix().squaredNorm() < limit * limit) kernel.emplace_back(dx, dy, dz);
      }
    }
  }
  for (const std::size_t linear : point_voxels_) {
    const VoxelIndex centre = fromLinear(linear);
    for (const VoxelIndex& offset : kernel) {
      const VoxelIndex index = centre + offset;
      if (contains(index)) cells_[linearIndex(index)] |= kBlocked;
    }
  }
}

bool VoxelGrid::isRangeFree(const VoxelIndex& lo, const VoxelIndex& hi) const {
  if (!contains(lo) || !contains(hi)) return false;
  for (int z = lo.z(); z <= hi.z(); ++z) {
    for (int y = lo.y(); y <= hi.y(); ++y) {
      std::size_t linear = linearIndex(VoxelIndex(lo.x(), y, z));
      for (int x = lo.x(); x <= hi.x(); ++x, ++linear) {
        if (!isFreeLinear(linear)) return false;
      }
    }
  }
  return true;
}

std::optional<VoxelIndex> VoxelGrid::indexOf(const Eigen::Vector3d& p_world) const {
  if (!p_world.allFinite()) return std::nullopt;
  const Eigen::Array3d cell = ((p_world - origin_) / resolution_).array().floor();
  if ((cell < 0.0).any() || (cell >= dims_.array().cast<double>()).any()) return std::nullopt;
  return cell.cast<int>().matrix();
}

VoxelIndex VoxelGrid::worldToIndex(const Eigen::Vector3d& p_world) const {
  return ((p_world - origin_) / resolution_).array().floor().cast<int>().matrix();
}

common::AxisBox VoxelGrid::rangeBox(const VoxelIndex& lo, const VoxelIndex& hi) const {
  return {origin_ + lo.cast<double>() * resolution_, origin_ + (hi.array() + 1).cast<double>().matrix() * resolution_};
}

std::optional<VoxelIndex> VoxelGrid::nearestFree(const VoxelIndex& index, double max_distance) const {
  return nearestFreeWhere(index, max_distance, [](const VoxelIndex&) { return true; });
}

std::optional<VoxelIndex> VoxelGrid::nearestFreeWhere(const VoxelIndex& index, double max_distance,
                                                      const std::function<bool(const VoxelIndex&)>& accept) const {
  if (isFree(index) && accept(index)) return index;
  // Clamp in double before the cast: no search reaches further than across the grid.
  const int reach = static_cast<int>(std::min(std::floor(max_distance / resolution_), static_cast<double>(dims_.maxCoeff())));
  const std::int64_t reach2 = static_cast<std::int64_t>(reach) * reach;
  std::optional<VoxelIndex> best;
  std::int64_t best2 = reach2 + 1;
  // Shells of growing Chebyshev radius r hold only voxels with d² >= r², so the search
  // stops at the first shell that cannot beat the best found.
  for (int r = 1; r <= reach && static_cast<std::int64_t>(r) * r < best2; ++r) {
    for (int dz = -r; dz <= r; ++dz) {
      for (int dy = -r; dy <= r; ++dy) {
        const bool on_face = std::abs(dz) == r || std::abs(dy) == r;
        for (int dx = -r; dx <= r; dx += on_face ? 1 : 2 * r) {
          const std::int64_t d2 = static_cast<std::int64_t>(dx) * dx + static_cast<std::int64_t>(dy) * dy +
                                  static_cast<std::int64_t>(dz) * dz;
          // Strictly closer wins, so ties keep the first in shell, z, y, x order: deterministic.
          if (d2 > reach2 || d2 >= best2) continue;
          const VoxelIndex candidate = index + VoxelIndex(dx, dy, dz);
          if (!isFree(candidate) || !accept(candidate)) continue;
          best = candidate;
          best2 = d2;
        }
      }
    }
  }
  return best;
}

VoxelIndex VoxelGrid::fromLinearWide(std::size_t linear) const {
  const auto nx = static_cast<std::size_t>(dims_.x());
  const auto ny = static_cast<std::size_t>(dims_.y());
  return VoxelIndex(static_cast<int>(linear % nx), static_cast<int>((linear / nx) % ny),
                    static_cast<int>(linear / (nx * ny)));
}

std::size_t VoxelGrid::occupiedCount() const {
  return static_cast<std::size_t>(std::count_if(cells_.begin(), cells_.end(), [](std::uint8_t c) { return (c & kOccupied) != 0; }));
}

std::size_t VoxelGrid::blockedCount() const {
  return static_cast<std::size_t>(std::count_if(cells_.begin(), cells_.end(), [](std::uint8_t c) { return (c & kBlocked) != 0; }));
}

}  // namespace quadtrack::map
