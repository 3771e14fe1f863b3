#pragma once
// The 26 moves of a voxel grid with the block rule (a step may not cut a blocked corner),
// their fixed-point costs, and 27-bit neighbourhood masks: shared by A*, jump-point pruning
// and their tests.

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "map/voxel_grid.hpp"

namespace quadtrack::planning {

/// Fixed-point cost units per voxel edge. Integer sums make equal-cost paths tie exactly
/// (floating-point sums differ in the last bits with the order of the additions); the
/// rounding of sqrt(2) and sqrt(3), at most 2^-21 of an edge per step, is far below any cost
/// difference that matters for flying.
inline constexpr double kCostUnit = 1048576.0;

/// Bit of a neighbourhood offset d ∈ {-1, 0, 1}^3: (dz+1)·9 + (dy+1)·3 + (dx+1); the
/// centre is bit 13.
inline std::uint32_t offsetBit(const map::VoxelIndex& d) { return 1u << ((d.z() + 1) * 9 + (d.y() + 1) * 3 + (d.x() + 1)); }
/// Number 0..26 of a neighbourhood offset (13 is the centre).
inline int offsetNumber(const map::VoxelIndex& d) { return (d.z() + 1) * 9 + (d.y() + 1) * 3 + (d.x() + 1); }
/// Mask with the centre and all 26 neighbours free.
inline constexpr std::uint32_t kNeighbourhoodFree = (1u << 27) - 1;
/// Bits of every cell of the box spanned by two offsets in {-1, 0, 1}^3.
std::uint32_t blockBits(const map::VoxelIndex& a, const map::VoxelIndex& b);

/// One of the 26 moves.
struct GridMove {
  map::VoxelIndex offset;
  int dimension = 0;          ///< 1 straight, 2 face diagonal, 3 space diagonal
  std::int64_t cost = 0;      ///< fixed point, kCostUnit per voxel edge
  std::int64_t delta = 0;     ///< linear index offset of the target in the grid it was made for
  std::uint32_t bit = 0;      ///< offsetBit(offset)
  std::uint32_t block = 0;    ///< bits of the block the move spans, centre excluded: all must be free
};

/// Fixed-point cost of a move of this dimension (1, 2 or 3).
std::int64_t moveCost(int dimension);
/// The 26 moves, in offsetNumber order, with linear deltas for a grid of these dimensions.
std::vector<GridMove> makeGridMoves(const Eigen::Vector3i& dims);
/// Fixed-point 3D octile distance: the exact shortest 26-connected cost on an empty grid.
std::int64_t octileCost(const map::VoxelIndex& a, const map::VoxelIndex& b);
/// Free-cell mask of the neighbourhood of a voxel (centre bit set when it is free); cells
/// outside the grid count as blocked.
std::uint32_t neighbourhoodMask(const map::VoxelGrid& grid, const std::vector<GridMove>& moves, std::size_t linear,
                                const map::VoxelIndex& voxel);

}  // namespace quadtrack::planning
