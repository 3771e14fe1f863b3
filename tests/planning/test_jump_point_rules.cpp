#include <gtest/gtest.h>

#include <bitset>

#include "planning/grid_moves.hpp"
#include "planning/jump_point_rules.hpp"

namespace quadtrack::planning {
namespace {

using map::VoxelIndex;

std::uint32_t bitOf(int dx, int dy, int dz) { return offsetBit(VoxelIndex(dx, dy, dz)); }
int numberOf(int dx, int dy, int dz) { return offsetNumber(VoxelIndex(dx, dy, dz)); }

// In free space the canonical (higher dimension first) successors: 1, 3 and 7.
TEST(JumpPointRules, NaturalSuccessorsAreTheCanonicalOnes) {
  const JumpPointRules rules;
  EXPECT_EQ(rules.natural(numberOf(1, 0, 0)), bitOf(1, 0, 0));
  EXPECT_EQ(rules.natural(numberOf(0, -1, 0)), bitOf(0, -1, 0));
  EXPECT_EQ(rules.natural(numberOf(1, -1, 0)), bitOf(1, -1, 0) | bitOf(1, 0, 0) | bitOf(0, -1, 0));
  EXPECT_EQ(rules.natural(numberOf(1, 1, 1)), bitOf(1, 1, 1) | bitOf(1, 1, 0) | bitOf(1, 0, 1) | bitOf(0, 1, 1) |
                                                  bitOf(1, 0, 0) | bitOf(0, 1, 0) | bitOf(0, 0, 1));
  for (const GridMove& move : makeGridMoves(Eigen::Vector3i::Constant(3))) {
    const int incoming = offsetNumber(move.offset);
    const std::size_t expected = move.dimension == 1 ? 1 : move.dimension == 2 ? 3 : 7;
    EXPECT_EQ(std::bitset<27>(rules.natural(incoming)).count(), expected) << move.offset.transpose();
    EXPECT_EQ(rules.successors(incoming, kNeighbourhoodFree), rules.natural(incoming));
    EXPECT_FALSE(rules.hasForced(incoming, kNeighbourhoodFree));
  }
  EXPECT_EQ(std::bitset<27>(rules.natural(JumpPointRules::kNoParent)).count(), 26u);
}

// Moving +x past the end of a wall on the +y side: the step to +y becomes forced, since
// the parent's diagonal to it would cut the wall's corner.
TEST(JumpPointRules, ObstacleBehindASideForcesTheSideStep) {
  const JumpPointRules rules;
  const int east = numberOf(1, 0, 0);
  const std::uint32_t free = kNeighbourhoodFree & ~bitOf(-1, 1, 0);
  EXPECT_TRUE(rules.hasForced(east, free));
  const std::uint32_t successors = rules.successors(east, free);
  EXPECT_NE(successors & bitOf(0, 1, 0), 0u);
  EXPECT_NE(successors & bitOf(1, 0, 0), 0u);
  // An obstacle ahead-side does not force anything: the straight run simply goes on.
  EXPECT_FALSE(rules.hasForced(east, kNeighbourhoodFree & ~bitOf(1, 1, 0)));
  // A blocked step is never a successor, natural or not.
  EXPECT_EQ(rules.successors(east, kNeighbourhoodFree & ~bitOf(1, 0, 0)) & bitOf(1, 0, 0), 0u);
}

TEST(GridMoves, CostsBlocksAndOctileDistance) {
  const std::vector<GridMove> moves = makeGridMoves(Eigen::Vector3i(10, 20, 30));
  ASSERT_EQ(moves.size(), 26u);
  for (const GridMove& move : moves) {
    EXPECT_EQ(move.delta, move.offset.x() + 10 * move.offset.y() + 200 * move.offset.z());
    // A move needs 2^dimension - 1 voxels free: its block without the start voxel.
    EXPECT_EQ(std::bitset<27>(move.block).count(), (1u << move.dimension) - 1);
    EXPECT_NEAR(static_cast<double>(move.cost) / kCostUnit, std::sqrt(move.dimension), 1.0 / kCostUnit);
  }
  EXPECT_EQ(octileCost(VoxelIndex(0, 0, 0), VoxelIndex(3, -1, 2)), moveCost(3) + moveCost(2) + moveCost(1));
  EXPECT_EQ(octileCost(VoxelIndex(5, 5, 5), VoxelIndex(5, 5, 5)), 0);
}

}  // namespace
}  // namespace quadtrack::planning
