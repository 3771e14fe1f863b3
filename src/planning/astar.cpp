#include "planning/astar.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <new>
#include <type_traits>

#include <fmt/format.h>

#include "common/validation.hpp"

namespace quadtrack::planning {
namespace {

using map::VoxelIndex;

VoxelIndex signOf(const VoxelIndex& d) { return d.cwiseMax(-1).cwiseMin(1); }

}  // namespace

bool AStarOptions::isValid(std::string* error) const {
  if (max_expansions == 0) return common::reportInvalid(error, "astar.max_expansions must be at least 1");
  if (max_jump_steps < 1) return common::reportInvalid(error, "astar.max_jump_steps must be at least 1");
  if (!std::isfinite(endpoint_search_radius) || endpoint_search_radius < 0.0) {
    return common::reportInvalid(error, "astar.endpoint_search_radius must be a finite number >= 0");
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

void AStarPlanner::relax(std::uint32_t node, std::int64_t g, std::uint32_t parent, const VoxelIndex& voxel,
                         const VoxelIndex& goal) {
  NodeState& state = nodes_[node];
  if (state.stamp == closed_stamp_) return;
  if (state.stamp == seen_stamp_ && g >= state.g) return;
  state = {g, parent, seen_stamp_};
  // Keyed on f = g + h, which never decreases along the search because h is consistent.
  open_.push({static_cast<std::uint64_t>(g + octileCost(voxel, goal)), node});
}

void AStarPlanner::expandNeighbours(const SearchContext& context, std::uint32_t node, const VoxelIndex& voxel,
                                    std::uint32_t free) {
  const std::int64_t g = nodes_[node].g;
  for (const GridMove& move : context.moves) {
    if ((free & move.block) != move.block) continue;
    const auto next = static_cast<std::uint32_t>(static_cast<std::int64_t>(node) + move.delta);
    relax(next, g + move.cost, node, voxel + move.offset, context.goal);
  }
}

void AStarPlanner::expandJumpPoint(const SearchContext& context, std::uint32_t node, const VoxelIndex& voxel,
                                   std::uint32_t free) {
  const NodeState state = nodes_[node];
  const int incoming = node == context.start_node
                           ? JumpPointRules::kNoParent
                           : offsetNumber(signOf(voxel - context.grid.fromLinear(state.parent)));
  const std::uint32_t successors = rules_.successors(incoming, free);
  for (const GridMove& move : context.moves) {
    if ((successors & move.bit) == 0) continue;
    const std::optional<JumpTarget> target = jump(context, voxel, node, move);
    if (target) relax(target->node, state.g + target->steps * move.cost, node, target->voxel, context.goal);
  }
}

std::optional<AStarPlanner::JumpTarget> AStarPlanner::jump(const SearchContext& context, VoxelIndex voxel,
                                                           std::uint32_t node, const GridMove& move) const {
  const int incoming = offsetNumber(move.offset);
  // The caller has checked that the first step is open.
  for (std::int64_t steps = 1;; ++steps) {
    voxel += move.offset;
    node = static_cast<std::uint32_t>(static_cast<std::int64_t>(node) + move.delta);
    if (node == context.goal_node || steps == options_.max_jump_steps) return JumpTarget{node, voxel, steps};
    const std::uint32_t free = neighbourhoodMask(context.grid, context.moves, node, voxel);
    if (rules_.hasForced(incoming, free)) return JumpTarget{node, voxel, steps};
    if (move.dimension > 1) {
      // A diagonal run stops where one of its lower-dimensional natural branches finds a
      // jump point: the branch is then searched from here, when this voxel is expanded.
      const std::uint32_t branches = rules_.natural(incoming) & ~move.bit;
      for (const GridMove& branch : context.moves) {
        if ((branches & branch.bit) == 0 || (free & branch.block) != branch.block) continue;
        if (jump(context, voxel, node, branch)) return JumpTarget{node, voxel, steps};
      }
    }
    if ((free & move.block) != move.block) return std::nullopt;
  }
}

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
  if (!nodes_ || node_count_ != n) {
    // calloc's zeros are every node's unseen state (stamp 0), and for a large array it maps
    // zero pages that the kernel provides on first touch: a fresh planner pays for the pages
    // its search reaches, not for zeroing the whole map (paper_obstacles: 3 MB, most of a
    // one-shot plan's 6.5 ms of A*).
    // NodeState is an implicit-lifetime aggregate: calloc's storage holds its objects (C++20).
    static_assert(std::is_aggregate_v<NodeState> && std::is_trivially_destructible_v<NodeState>);
    auto* fresh = static_cast<NodeState*>(std::calloc(n, sizeof(NodeState)));
    if (fresh == nullptr) throw std::bad_alloc();  // the previous array stays as it was
    nodes_.reset(fresh);
    node_count_ = n;
    generation_ = 0;
  }
  // Stamps 2·generation and 2·generation + 1 must be unused: start over before they wrap.
  if (++generation_ >= (1u << 31) - 1) {
    for (std::size_t k = 0; k < node_count_; ++k) nodes_[k].stamp = 0;
    generation_ = 1;
  }
  seen_stamp_ = 2 * generation_;
  closed_stamp_ = seen_stamp_ + 1;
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
  const SearchContext context{grid, makeGridMoves(grid.dims()), goal, static_cast<std::uint32_t>(grid.linearIndex(start)),
                              static_cast<std::uint32_t>(grid.linearIndex(goal))};
  nodes_[context.start_node] = {0, context.start_node, seen_stamp_};
  open_.push({static_cast<std::uint64_t>(octileCost(start, goal)), context.start_node});

  while (!open_.empty()) {
    // Equal f pops last in first out: the node reached last, deepest along its plateau,
    // goes first, which keeps runs of equal steps together (paths with few bends).
    const std::uint32_t node = open_.pop().value;
    if (nodes_[node].stamp == closed_stamp_) continue;  // a stale duplicate of a node already expanded
    nodes_[node].stamp = closed_stamp_;
    if (node == context.goal_node) {
      tracePath(grid, context.start_node, context.goal_node, result);
      return result;
    }
    if (result.expansions == options_.max_expansions) {
      result.status = PathStatus::kBudgetExhausted;
      result.message += fmt::format("no path found within {} expansions", options_.max_expansions);
      return result;
    }
    ++result.expansions;
    const VoxelIndex voxel = grid.fromLinear(node);
    const std::uint32_t free = neighbourhoodMask(grid, context.moves, node, voxel);
    if (options_.jump_points) {
      expandJumpPoint(context, node, voxel, free);
    } else {
      expandNeighbours(context, node, voxel, free);
    }
  }
  result.status = PathStatus::kUnreachable;
  result.message += "the goal cannot be reached from the start through free space";
  return result;
}

void AStarPlanner::tracePath(const map::VoxelGrid& grid, std::uint32_t start, std::uint32_t goal,
                             PathResult& result) const {
  // Consecutive nodes of the tree lie on one straight or diagonal run (one step apart
  // without jump points): walk each run voxel by voxel.
  for (std::uint32_t node = goal; node != start; node = nodes_[node].parent) {
    const VoxelIndex to = grid.fromLinear(node);
    const VoxelIndex from = grid.fromLinear(nodes_[node].parent);
    const VoxelIndex step = signOf(to - from);
    for (VoxelIndex v = to; v != from; v -= step) result.voxels.push_back(v);
  }
  result.voxels.push_back(grid.fromLinear(start));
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
