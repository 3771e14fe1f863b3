#include "planning/astar.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include <fmt/format.h>

namespace quadtrack::planning {
namespace {

using map::VoxelIndex;

// Fixed-point step costs: 2^31 per voxel edge. Exact integer sums make equal-cost paths
// tie exactly (floating-point f values differ in the last bits with the order of the
// additions, which scatters the tie-breaking). The rounding, at most 2^-32 of an edge per
// step, is far below any real cost difference; int64 holds 2e9 steps of sqrt(3).
constexpr double kCostUnit = 2147483648.0;
const std::int64_t kCostStraight = std::llround(kCostUnit);
const std::int64_t kCostFaceDiagonal = std::llround(kCostUnit * std::sqrt(2.0));
const std::int64_t kCostSpaceDiagonal = std::llround(kCostUnit * std::sqrt(3.0));

// One of the 26 moves, with the voxels (besides the target) that must be free for it.
struct Move {
  VoxelIndex offset;
  std::int64_t cost;                    // fixed point
  std::int64_t delta;                   // linear index offset of the target
  std::array<std::int64_t, 7> needed;   // linear offsets of the block's voxels, target included
  int needed_count;
};

std::vector<Move> makeMoves(const map::VoxelGrid& grid) {
  const std::int64_t sx = 1;
  const std::int64_t sy = grid.dims().x();
  const std::int64_t sz = static_cast<std::int64_t>(grid.dims().x()) * grid.dims().y();
  std::vector<Move> moves;
  for (int dz = -1; dz <= 1; ++dz) {
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        if (dx == 0 && dy == 0 && dz == 0) continue;
        Move move{VoxelIndex(dx, dy, dz), 0, dx * sx + dy * sy + dz * sz, {}, 0};
        const int nonzero = std::abs(dx) + std::abs(dy) + std::abs(dz);
        move.cost = nonzero == 1 ? kCostStraight : nonzero == 2 ? kCostFaceDiagonal : kCostSpaceDiagonal;
        // Every corner of the block spanned by the move: e_k ∈ {0, d_k}, e ≠ 0.
        for (int mask = 1; mask < 8; ++mask) {
          const int ex = (mask & 1) ? dx : 0;
          const int ey = (mask & 2) ? dy : 0;
          const int ez = (mask & 4) ? dz : 0;
          if ((mask & 1 && dx == 0) || (mask & 2 && dy == 0) || (mask & 4 && dz == 0)) continue;
          move.needed[static_cast<std::size_t>(move.needed_count++)] = ex * sx + ey * sy + ez * sz;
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
  if (g_.size() != n) {
    g_.assign(n, 0);
    parent_.assign(n, 0);
    stamp_.assign(n, 0);
    generation_ = 0;
  }
  // Stamps 2·generation and 2·generation + 1 must be unused: start over before they wrap.
  if (++generation_ >= (1u << 31) - 1) {
    std::fill(stamp_.begin(), stamp_.end(), 0u);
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
  // Min-heap on f; equal f: smaller h first (nearer the goal).
  const auto later = [](const OpenEntry& a, const OpenEntry& b) { return a.f > b.f || (a.f == b.f && a.h > b.h); };

  g_[start_node] = 0;
  stamp_[start_node] = seen;
  const std::int64_t h_start = octileDistance(start, goal);
  open_.push_back({h_start, h_start, start_node});

  while (!open_.empty()) {
    std::pop_heap(open_.begin(), open_.end(), later);
    const OpenEntry entry = open_.back();
    open_.pop_back();
    const std::uint32_t node = entry.node;
    if (stamp_[node] == closed) continue;  // a stale duplicate of a node already expanded
    stamp_[node] = closed;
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
    const std::int64_t g_node = g_[node];
    for (const Move& move : moves) {
      const VoxelIndex next = voxel + move.offset;
      if (!grid.contains(next)) continue;
      const auto next_node = static_cast<std::uint32_t>(static_cast<std::int64_t>(node) + move.delta);
      if (stamp_[next_node] == closed) continue;
      bool passable = true;
      for (int k = 0; k < move.needed_count && passable; ++k) {
        passable = grid.isFreeLinear(static_cast<std::size_t>(static_cast<std::int64_t>(node) + move.needed[static_cast<std::size_t>(k)]));
      }
      if (!passable) continue;
      const std::int64_t g_next = g_node + move.cost;
      if (stamp_[next_node] == seen && g_next >= g_[next_node]) continue;
      stamp_[next_node] = seen;
      g_[next_node] = g_next;
      parent_[next_node] = node;
      const std::int64_t h_next = octileDistance(next, goal);
      open_.push_back({g_next + h_next, h_next, next_node});
      std::push_heap(open_.begin(), open_.end(), later);
    }
  }
  result.status = PathStatus::kUnreachable;
  result.message += "the goal cannot be reached from the start through free space";
  return result;
}

void AStarPlanner::tracePath(const map::VoxelGrid& grid, std::uint32_t start, std::uint32_t goal,
                             PathResult& result) const {
  for (std::uint32_t node = goal;; node = parent_[node]) {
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
