#pragma once
// Front end of the planner (paper section III-C): A* over the inflated voxel grid, giving
// the discrete collision-free path that seeds the flight corridor.

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "map/voxel_grid.hpp"
#include "planning/grid_moves.hpp"
#include "planning/jump_point_rules.hpp"
#include "planning/monotone_queue.hpp"

namespace quadtrack::planning {

/// Options of the A* search.
struct AStarOptions {
  std::size_t max_expansions = 4'000'000;  ///< node budget; the search stops with kBudgetExhausted
  double endpoint_search_radius = 0.5;      ///< m; a blocked start or goal moves to a free voxel this near
  /// Jump-point search: same optimal cost, far fewer queue operations. Off: every
  /// neighbour is expanded (the plain A* baseline).
  bool jump_points = true;
  /// A run stops after this many steps and becomes a jump point (safe for optimality): it
  /// bounds the volume a diagonal run sweeps through its branches. 2 executed the fewest
  /// instructions on the Btraj-scale map (3 and 4 win slightly on the paper scenario).
  std::int64_t max_jump_steps = 2;

  /// False, with a message naming the option, when a value is out of range.
  bool isValid(std::string* error) const;
};

/// Outcome of a search.
enum class PathStatus {
  kOk,
  kInvalidInput,      ///< non-finite start or goal, or invalid options
  kStartOutsideMap,   ///< the start lies outside the grid
  kGoalOutsideMap,    ///< the goal lies outside the grid
  kStartBlocked,      ///< no free voxel within endpoint_search_radius of the start
  kGoalBlocked,       ///< no free voxel within endpoint_search_radius of the goal
  kUnreachable,       ///< the free space of the start does not contain the goal
  kBudgetExhausted,   ///< max_expansions reached before the goal
};

/// Stable lower-case name of a status ("ok", "unreachable", ...), as written to JSON.
const char* toString(PathStatus status);

/// A path from start to goal, or the reason there is none.
struct PathResult {
  PathStatus status = PathStatus::kInvalidInput;
  std::string message;                        ///< human-readable detail of the status
  std::vector<map::VoxelIndex> voxels;        ///< start voxel .. goal voxel, 26-connected
  std::vector<Eigen::Vector3d> points_world;  ///< voxel centres; first and last are start_world, goal_world
  double cost = 0.0;                          ///< m, length through the voxel centres (what A* minimises)
  std::size_t expansions = 0;                 ///< nodes expanded
  bool start_moved = false;                   ///< the start was blocked and moved to a free voxel
  bool goal_moved = false;                    ///< the goal was blocked and moved to a free voxel
  Eigen::Vector3d start_world = Eigen::Vector3d::Zero();  ///< the start used (after any move)
  Eigen::Vector3d goal_world = Eigen::Vector3d::Zero();   ///< the goal used (after any move)

  bool ok() const { return status == PathStatus::kOk; }
};

/// 26-connected A* on the free voxels of a VoxelGrid.
///
/// A diagonal step is allowed only when every voxel of the 2×2 (or 2×2×2) block it
/// crosses is free, so the segment between consecutive path points never leaves the
/// free voxels and consecutive corridor cubes can always share a volume. The heuristic is
/// the 3D octile distance, exact on an empty grid and so admissible and consistent: the
/// returned path has minimal cost. Costs are fixed-point integers (2^-20 of a voxel edge),
/// so that equal-cost paths tie exactly; among nodes of equal f, the one reached last is
/// expanded first, which goes straight on along a plateau and gives paths with few bends.
/// With jump_points (the default), successors are pruned as in jump-point search
/// (JumpPointRules) and straight and diagonal runs through free space are scanned
/// without queue operations; expansions then count jump points.
/// The planner keeps its work arrays between searches; it is move-only and not thread-safe.
class AStarPlanner {
 public:
  explicit AStarPlanner(AStarOptions options = {});

  /// Searches from start_world to goal_world (m). Never throws for bad points: see status.
  PathResult search(const map::VoxelGrid& grid, const Eigen::Vector3d& start_world, const Eigen::Vector3d& goal_world);

  const AStarOptions& options() const { return options_; }

 private:
  // What every expansion of one search needs.
  struct SearchContext {
    const map::VoxelGrid& grid;
    std::vector<GridMove> moves;
    map::VoxelIndex goal;
    std::uint32_t start_node;
    std::uint32_t goal_node;
  };
  // Where a jump stopped, and after how many steps of its move.
  struct JumpTarget {
    std::uint32_t node;
    map::VoxelIndex voxel;
    std::int64_t steps;
  };

  bool resolveEndpoint(const map::VoxelGrid& grid, const Eigen::Vector3d& p_world, bool is_start, PathResult& result,
                       map::VoxelIndex& voxel) const;
  void prepare(const map::VoxelGrid& grid);
  void relax(std::uint32_t node, std::int64_t g, std::uint32_t parent, const map::VoxelIndex& voxel,
             const map::VoxelIndex& goal);
  void expandNeighbours(const SearchContext& context, std::uint32_t node, const map::VoxelIndex& voxel,
                        std::uint32_t free);
  void expandJumpPoint(const SearchContext& context, std::uint32_t node, const map::VoxelIndex& voxel,
                       std::uint32_t free);
  std::optional<JumpTarget> jump(const SearchContext& context, map::VoxelIndex voxel, std::uint32_t node,
                                 const GridMove& move) const;
  void tracePath(const map::VoxelGrid& grid, std::uint32_t start, std::uint32_t goal, PathResult& result) const;

  AStarOptions options_;
  JumpPointRules rules_;
  // Search state of one voxel, together so that a neighbour costs one cache line. Valid
  // only when stamp says the voxel was touched in this search.
  struct NodeState {
    std::int64_t g = 0;          // fixed-point cost from the start
    std::uint32_t parent = 0;    // linear index
    std::uint32_t stamp = 0;     // 2·generation: seen; 2·generation + 1: closed
  };
  // Zero pages from calloc (see prepare): a search touches only the voxels it reaches.
  struct FreeDeleter {
    void operator()(NodeState* nodes) const { std::free(nodes); }
  };
  std::unique_ptr<NodeState[], FreeDeleter> nodes_;
  std::size_t node_count_ = 0;  // length of nodes_ (0 before the first search)
  std::uint32_t generation_ = 0;
  std::uint32_t seen_stamp_ = 0;
  std::uint32_t closed_stamp_ = 1;
  MonotoneQueue open_;
};

}  // namespace quadtrack::planning
