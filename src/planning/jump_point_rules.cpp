#include "planning/jump_point_rules.hpp"

#include "planning/grid_moves.hpp"

namespace quadtrack::planning {
namespace {

using map::VoxelIndex;

bool isNeighbourOffset(const VoxelIndex& d) { return !d.isZero() && d.cwiseAbs().maxCoeff() <= 1; }

// The cells that the paths making the step x -> x + f redundant (x entered by e) need free.
std::vector<std::uint32_t> dominatingPaths(const GridMove& e, const GridMove& f, const std::vector<GridMove>& moves) {
  const VoxelIndex parent = -e.offset;  // p, relative to x
  const VoxelIndex target = f.offset;   // m, relative to x
  const VoxelIndex travel = target - parent;
  if (travel.isZero()) return {0u};                                        // back to the parent
  if (travel.cwiseAbs().maxCoeff() <= 1) return {blockBits(parent, target)};  // one step, always shorter
  std::vector<std::uint32_t> paths;
  const std::int64_t through_x = e.cost + f.cost;
  for (const GridMove& u : moves) {
    const VoxelIndex via = parent + u.offset;  // q, relative to x
    const VoxelIndex rest = target - via;
    if (via.isZero() || via.cwiseAbs().maxCoeff() > 1 || !isNeighbourOffset(rest)) continue;
    const std::int64_t alternative = u.cost + moveCost(rest.cwiseAbs().sum());
    const bool canonical_tie = alternative == through_x && u.dimension > e.dimension;
    if (alternative < through_x || canonical_tie) paths.push_back(blockBits(parent, via) | blockBits(via, target));
  }
  return paths;
}

}  // namespace

JumpPointRules::JumpPointRules() {
  const std::vector<GridMove> moves = makeGridMoves(Eigen::Vector3i::Constant(3));
  for (const GridMove& f : moves) block_[static_cast<std::size_t>(offsetNumber(f.offset))] = f.block;
  natural_[kNoParent] = kNeighbourhoodFree & ~offsetBit(VoxelIndex::Zero());
  for (const GridMove& e : moves) {
    const auto incoming = static_cast<std::size_t>(offsetNumber(e.offset));
    for (const GridMove& f : moves) {
      const auto outgoing = static_cast<std::size_t>(offsetNumber(f.offset));
      dominating_[incoming][outgoing] = dominatingPaths(e, f, moves);
      if (dominating_[incoming][outgoing].empty()) {
        natural_[incoming] |= f.bit;
      } else {
        unnatural_[incoming].push_back(static_cast<std::uint8_t>(outgoing));
      }
    }
  }
}

bool JumpPointRules::isSuccessor(std::size_t in, std::size_t out, std::uint32_t free) const {
  if ((free & block_[out]) != block_[out]) return false;
  for (const std::uint32_t path : dominating_[in][out]) {
    if ((free & path) == path) return false;
  }
  return true;
}

std::uint32_t JumpPointRules::successors(int incoming, std::uint32_t free) const {
  const auto in = static_cast<std::size_t>(incoming);
  if (free == kNeighbourhoodFree) return natural_[in];
  std::uint32_t result = 0;
  for (std::size_t out = 0; out < 27; ++out) {
    if (out != static_cast<std::size_t>(kNoParent) && isSuccessor(in, out, free)) result |= 1u << out;
  }
  return result;
}

bool JumpPointRules::hasForced(int incoming, std::uint32_t free) const {
  if (free == kNeighbourhoodFree) return false;
  const auto in = static_cast<std::size_t>(incoming);
  for (const std::uint8_t out : unnatural_[in]) {
    if (isSuccessor(in, out, free)) return true;
  }
  return false;
}

}  // namespace quadtrack::planning
