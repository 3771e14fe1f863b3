#include "planning/astar.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include <fmt/format.h>

namespace quadtrack::planning {
namespace {

using map::VoxelIndex;

// Fixed-point step costs: 2^20 per voxel edge. Exact integer sums make equal-cost paths
// tie exactly (floating-point f values differ in the last bits with the order of the
// additions, which scatters the tie-breaking). The rounding, at most 2^-21 of an edge per
// step, is far below any cost difference that matters for flying.
constexpr double kCostUnit = 1048576.0;
const std::int64_t kCostStraight = std::llround(kCostUnit);
const std::int64_t kCostFaceDiagonal = std::llround(kCostUnit * std::sqrt(2.0));
const std::int64_t kCostSpaceDiagonal = std::llround(kCostUnit * std::sqrt(3.0));

// One of the 26 moves. Moves are numbered by their offset, (dz+1)·9 + (dy+1)·3 + (dx+1),
// so the free neighbours of a node fit one bit mask and a move's block check is one AND.
struct Move {
  VoxelIndex offset;
  std::int64_t cost;          // fixed point
  std::int64_t delta;         // linear index offset of the target
  std::uint32_t bit;          // this move's bit
  std::uint32_t needed_mask;  // bits of every voxel of the block the move spans, target included
};

std::uint32_t moveBit(int dx, int dy, int dz) { return 1u << ((dz + 1) * 9 + (dy + 1) * 3 + (dx + 1)); }

std::vector<Move> makeMoves(const map::VoxelGrid& grid) {
  const std::int64_t sy = grid.dims().x();
  const std::int64_t sz = static_cast<std::int64_t>(grid.dims().x()) * grid.dims().y();
  std::vector<Move> moves;
  for (int dz = -1; dz <= 1; ++dz) {
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if (dx == 0 && dy == 0 && dz == 0) continue;
        const int nonzero = std::abs(dx) + std::abs(dy) + std::abs(dz);
        Move move{VoxelIndex(dx, dy, dz),
                  nonzero == 1 ? kCostStraight : nonzero == 2 ? kCostFaceDiagonal : kCostSpaceDiagonal,
                  dx + dy * sy + dz * sz, moveBit(dx, dy, dz), 0};
        // Every corner e of the block spanned by the move: e_k ∈ {0, d_k}, e ≠ 0.
        for (int ez : {0, dz}) {
          for (int ey : {0, dy}) {
            for (int ex : {0, dx}) {
              if (ex != 0 || ey != 0 || ez != 0) move.needed_mask |= moveBit(ex, ey, ez);
            }
          }
        }
        moves.push_back(move);
      }
    }
  }
  return moves;
}

// 3D octile distance in fixed point: the exact shortest 26-connected cost on an empty grid.
std::int64_t octileDistance(const VoxelIndex& a, const VoxelIndex& b) {
  std::array<std::int64_t, 3> d{std::abs(a.x() - b.x()), std::abs(a.y() - b.y()), std::abs(a.z() - b.z())};
  std::sort(d.begin(), d.end());  // d[0] <= d[1] <= d[2]
  return kCostSpaceDiagonal * d[0] + kCostFaceDiagonal * (d[1] - d[0]) + kCostStraight * (d[2] - d[1]);
}

// Bit mask of the free neighbours of a node; neighbours outside the grid are not free.
std::uint32_t freeNeighbours(const map::VoxelGrid& grid, const std::vector<Move>& moves, std::uint32_t node,
                             const VoxelIndex& voxel) {
  const bool interior = (voxel.array() > 0).all() && (voxel.array() < grid.dims().array() - 1).all();
  std::uint32_t free = 0;
  for (const Move& move : moves) {
    if (!interior && !grid.contains(voxel + move.offset)) continue;
    if (grid.isFreeLinear(static_cast<std::size_t>(static_cast<std::int64_t>(node) + move.delta))) free |= move.bit;
  }
  return free;
}

}  // namespace

bool AStarOptions::isValid(std::string* error) const {
  auto fail = [error](const std::string& message) {
    if (error != nullptr) *error = message;
    return false;
  };
  if (max_expansions == 0) return fail("astar.max_expansions must be at least 1");
  if (!std::isfinite(endpoint_search_radius) || endpoint_search_radius < 0.0) {
    return fail("astar.endpoint_search_radius must be a finite number >= 0");
  }
  return true;
}

const char* toString(PathStatus status) {
  switch (status) {
    case PathStatus::kOk: return "ok";
    case PathStatus::kInvalidInput: return "invalid_input";
    case PathStatus::kStartOutsideMap: return "start_outside_map";
    case PathStatus::kGoalOutsideMap: return "goal_outside_map";
    case PathStatus::kStartBlocked: return "start_blocked";
    case PathStatus::kGoalBlocked: return "goal_blocked";
    case PathStatus::kUnreachable: return "unreachable";
    case PathStatus::kBudgetExhausted: return "budget_exhausted";
  }
  return "unknown";
}

AStarPlanner::AStarPlanner(AStarOptions options) : options_(options) {}

bool AStarPlanner::resolveEndpoint(const map::VoxelGrid& grid, const Eigen::Vector3d& p_world, bool is_start,
                                   PathResult& result, VoxelIndex& voxel) const {
  const char* name = is_start ? "start" : "goal";
  const std::optional<VoxelIndex> index = grid.indexOf(p_world);
  if (!index) {
    result.status = is_start ? PathStatus::kStartOutsideMap : PathStatus::kGoalOutsideMap;
    result.message = fmt::format("the {} ({:.3f}, {:.3f}, {:.3f}) lies outside the map", name, p_world.x(), p_world.y(),
                                 p_world.z());
    return false;
  }
  Eigen::Vector3d used = p_world;
  const std::optional<VoxelIndex> free = grid.nearestFree(*index, options_.endpoint_search_radius);
  if (!free) {
    result.status = is_start ? PathStatus::kStartBlocked : PathStatus::kGoalBlocked;
    result.message = fmt::format("the {} is blocked and no free voxel lies within {} m", name,
                                 options_.endpoint_search_radius);
    return false;
  }
  if (*free != *index) {
    used = grid.voxelCenter(*free);
    (is_start ? result.start_moved : result.goal_moved) = true;
    result.message += fmt::format("the {} was blocked and moved {:.3f} m to ({:.3f}, {:.3f}, {:.3f}); ", name,
                                  (used - p_world).norm(), used.x(), used.y(), used.z());
  }
  (is_start ? result.start_world : result.goal_world) = used;
  voxel = *free;
  return true;
}

void AStarPlanner::prepare(const map::VoxelGrid& grid) {
  const std::size_t n = grid.voxelCount();
  if (nodes_.size() != n) {
    nodes_.assign(n, NodeState{});
    generation_ = 0;
  }
  // Stamps 2·generation and 2·generation + 1 must be unused: start over before they wrap.
  if (++generation_ >= (1u << 31) - 1) {
    for (NodeState& state : nodes_) state.stamp = 0;
    generation_ = 1;
  }
  open_.clear();
}

PathResult AStarPlanner::search(const map::VoxelGrid& grid, const Eigen::Vector3d& start_world,
                                const Eigen::Vector3d& goal_world) {
  PathResult result;
  std::string options_error;
  if (!options_.isValid(&options_error)) {
    result.message = options_error;
    return result;
  }
  if (!start_world.allFinite() || !goal_world.allFinite()) {
    result.message = "start and goal must be finite";
    return result;
  }
  VoxelIndex start;
  VoxelIndex goal;
  if (!resolveEndpoint(grid, start_world, true, result, start) || !resolveEndpoint(grid, goal_world, false, result, goal)) {
    return result;
  }

  prepare(grid);
  const std::vector<Move> moves = makeMoves(grid);
  const std::uint32_t seen = 2 * generation_;
  const std::uint32_t closed = seen + 1;
  const auto start_node = static_cast<std::uint32_t>(grid.linearIndex(start));
  const auto goal_node = static_cast<std::uint32_t>(grid.linearIndex(goal));

  nodes_[start_node] = {0, start_node, seen};
  const std::int64_t h_start = octileDistance(start, goal);
  // The queue is keyed on f = g + h, which never decreases along the search because h is
  // consistent. Equal f pops last in first out: the most recently reached node, deepest
  // along its plateau, goes first, which keeps runs of equal steps together.
  open_.push({static_cast<std::uint64_t>(h_start), start_node});

  while (!open_.empty()) {
    const std::uint32_t node = open_.pop().value;
    if (nodes_[node].stamp == closed) continue;  // a stale duplicate of a node already expanded
    nodes_[node].stamp = closed;
    if (node == goal_node) {
      tracePath(grid, start_node, goal_node, result);
      return result;
    }
    if (++result.expansions > options_.max_expansions) {
      result.status = PathStatus::kBudgetExhausted;
      result.message += fmt::format("no path found within {} expansions", options_.max_expansions);
      return result;
    }
    const VoxelIndex voxel = grid.fromLinear(node);
    const std::uint32_t free = freeNeighbours(grid, moves, node, voxel);
    const std::int64_t g_node = nodes_[node].g;
    for (const Move& move : moves) {
      if ((free & move.needed_mask) != move.needed_mask) continue;
      const auto next_node = static_cast<std::uint32_t>(static_cast<std::int64_t>(node) + move.delta);
      NodeState& next_state = nodes_[next_node];
      if (next_state.stamp == closed) continue;
      const std::int64_t g_next = g_node + move.cost;
      if (next_state.stamp == seen && g_next >= next_state.g) continue;
      next_state = {g_next, node, seen};
      const std::int64_t h_next = octileDistance(voxel + move.offset, goal);
      open_.push({static_cast<std::uint64_t>(g_next + h_next), next_node});
    }
  }
  result.status = PathStatus::kUnreachable;
  result.message += "the goal cannot be reached from the start through free space";
  return result;
}

void AStarPlanner::tracePath(const map::VoxelGrid& grid, std::uint32_t start, std::uint32_t goal,
                             PathResult& result) const {
  for (std::uint32_t node = goal;; node = nodes_[node].parent) {
    result.voxels.push_back(grid.fromLinear(node));
    if (node == start) break;
  }
  std::reverse(result.voxels.begin(), result.voxels.end());
  if (result.voxels.size() == 1) result.voxels.push_back(result.voxels.front());
  for (std::size_t i = 0; i < result.voxels.size(); ++i) {
    result.points_world.push_back(grid.voxelCenter(result.voxels[i]));
    if (i > 0) result.cost += (result.voxels[i] - result.voxels[i - 1]).cast<double>().norm() * grid.resolution();
  }
  result.points_world.front() = result.start_world;
  result.points_world.back() = result.goal_world;
  result.status = PathStatus::kOk;
  if (result.message.size() >= 2) result.message.resize(result.message.size() - 2);  // drop the trailing "; "
}

}  // namespace quadtrack::planning
