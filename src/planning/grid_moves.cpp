#include "planning/grid_moves.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace quadtrack::planning {

std::uint32_t blockBits(const map::VoxelIndex& a, const map::VoxelIndex& b) {
  const map::VoxelIndex lo = a.cwiseMin(b);
  const map::VoxelIndex hi = a.cwiseMax(b);
  std::uint32_t bits = 0;
  for (int z = lo.z(); z <= hi.z(); ++z) {
    for (int y = lo.y(); y <= hi.y(); ++y) {
      for (int x = lo.x(); x <= hi.x(); ++x) bits |= offsetBit(map::VoxelIndex(x, y, z));
    }
  }
  return bits;
}

std::int64_t moveCost(int dimension) {
  static const std::int64_t kCosts[4] = {0, std::llround(kCostUnit), std::llround(kCostUnit * std::sqrt(2.0)),
                                         std::llround(kCostUnit * std::sqrt(3.0))};
  return kCosts[dimension];
}

std::vector<GridMove> makeGridMoves(const Eigen::Vector3i& dims) {
  const std::int64_t sy = dims.x();
  const std::int64_t sz = static_cast<std::int64_t>(dims.x()) * dims.y();
  std::vector<GridMove> moves;
  for (int dz = -1; dz <= 1; ++dz) {
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const map::VoxelIndex d(dx, dy, dz);
        if (d.isZero()) continue;
        GridMove move;
        move.offset = d;
        move.dimension = d.cwiseAbs().sum();
        move.cost = moveCost(move.dimension);
        move.delta = dx + dy * sy + dz * sz;
        move.bit = offsetBit(d);
        // Every corner e of the block spanned by the move: e_k ∈ {0, d_k}, e ≠ 0.
        move.block = blockBits(map::VoxelIndex::Zero(), d) & ~offsetBit(map::VoxelIndex::Zero());
        moves.push_back(move);
      }
    }
  }
  return moves;
}

std::int64_t octileCost(const map::VoxelIndex& a, const map::VoxelIndex& b) {
  const std::int64_t dx = std::abs(a.x() - b.x());
  const std::int64_t dy = std::abs(a.y() - b.y());
  const std::int64_t dz = std::abs(a.z() - b.z());
  // d_min <= d_mid <= d_max without std::sort, which is slow on three elements.
  const std::int64_t d_min = std::min({dx, dy, dz});
  const std::int64_t d_max = std::max({dx, dy, dz});
  const std::int64_t d_mid = dx + dy + dz - d_min - d_max;
  return moveCost(3) * d_min + moveCost(2) * (d_mid - d_min) + moveCost(1) * (d_max - d_mid);
}

std::uint32_t neighbourhoodMask(const map::VoxelGrid& grid, const std::vector<GridMove>& moves, std::size_t linear,
                                const map::VoxelIndex& voxel) {
  if (grid.isClearLinear(linear)) return kNeighbourhoodFree;
  std::uint32_t free = grid.isFreeLinear(linear) ? offsetBit(map::VoxelIndex::Zero()) : 0u;
  const bool interior = (voxel.array() > 0).all() && (voxel.array() < grid.dims().array() - 1).all();
  for (const GridMove& move : moves) {
    if (!interior && !grid.contains(voxel + move.offset)) continue;
    if (grid.isFreeLinear(static_cast<std::size_t>(static_cast<std::int64_t>(linear) + move.delta))) free |= move.bit;
  }
  return free;
}

}  // namespace quadtrack::planning
