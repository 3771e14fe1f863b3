#pragma once
// Neighbour pruning of jump-point search (Harabor and Grastien, 2011) extended to the
// 26-connected voxel grid with the block rule of AStarPlanner.
//
// A voxel x entered from its parent p = x - e need not step to a neighbour m = x + f when
// another path from p to m, avoiding x and inside x's 3×3×3 neighbourhood, is shorter, or
// as short and canonical: among equal-cost paths the one that takes the higher-dimensional
// step first (space diagonals, then face diagonals, then straight steps). What survives
// in a fully free neighbourhood are the natural successors (1, 3 or 7 of them); the others
// that survive only because an obstacle blocks the alternative are forced, and make x a
// jump point. Restricting alternatives to the neighbourhood only keeps more successors,
// which costs speed, never optimality.

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace quadtrack::planning {

/// Precomputed pruning tables; immutable after construction.
class JumpPointRules {
 public:
  /// Incoming direction of the start voxel (no parent): every open step is a successor.
  static constexpr int kNoParent = 13;

  JumpPointRules();

  /// Successor moves (bits of offsetBit) of a voxel entered by the move numbered
  /// `incoming` (offsetNumber), given the free mask of its neighbourhood.
  std::uint32_t successors(int incoming, std::uint32_t free) const;
  /// The successors in a fully free neighbourhood.
  std::uint32_t natural(int incoming) const { return natural_[static_cast<std::size_t>(incoming)]; }
  /// True when a successor is not natural: the voxel must be a jump point.
  bool hasForced(int incoming, std::uint32_t free) const;

 private:
  bool isSuccessor(std::size_t in, std::size_t out, std::uint32_t free) const;

  // dominating_[incoming][outgoing]: for each path that makes the step redundant, the
  // neighbourhood cells it needs free. Empty: the step is natural.
  std::array<std::array<std::vector<std::uint32_t>, 27>, 27> dominating_;
  std::array<std::uint32_t, 27> natural_{};
  std::array<std::vector<std::uint8_t>, 27> unnatural_;  // outgoing moves that are not natural
  std::array<std::uint32_t, 27> block_{};  // cells the outgoing move needs free
};

}  // namespace quadtrack::planning
