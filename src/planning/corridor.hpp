#pragma once
// The safe flight corridor of paper section III-C: a chain of overlapping axis-aligned
// cubes of free space, grown around the A* path. The Bézier QP keeps every control point
// of segment j inside cube j (eq. 17), so the whole trajectory stays collision-free.

#include <cstddef>
#include <string>
#include <vector>

#include "common/axis_box.hpp"
#include "map/voxel_grid.hpp"

namespace quadtrack::planning {

/// Options of the corridor generation.
struct CorridorOptions {
  /// m; no cube grows longer than this along any axis (a seed of two voxels may already be)
  double max_box_size = 3.0;

  /// False, with a message naming the option, when a value is out of range.
  bool isValid(std::string* error) const;
};

/// One cube of the corridor: its world box, its voxel range and the path piece it covers.
struct CorridorBox {
  common::AxisBox box;                       ///< m, world; the union of the free voxels [lo, hi]
  map::VoxelIndex lo = map::VoxelIndex::Zero();  ///< inclusive voxel range
  map::VoxelIndex hi = map::VoxelIndex::Zero();
  std::size_t path_begin = 0;  ///< first path point covered
  std::size_t path_end = 0;    ///< one past the last; point path_begin - 1 lies in the previous cube too
};

/// Ordered cubes from the start to the goal; consecutive cubes overlap.
struct Corridor {
  std::vector<CorridorBox> boxes;
};

/// Outcome of corridor generation.
enum class CorridorStatus {
  kOk,
  kInvalidInput,  ///< invalid options, an empty path or a path not 26-connected
  kPathBlocked,   ///< a path voxel (or a step between two) is not free
};

/// Stable lower-case name of a status, as written to JSON.
const char* toString(CorridorStatus status);

/// A corridor, or the reason there is none.
struct CorridorResult {
  CorridorStatus status = CorridorStatus::kInvalidInput;
  std::string message;
  Corridor corridor;

  bool ok() const { return status == CorridorStatus::kOk; }
};

/// Grows the corridor along a 26-connected path of free voxels (AStarPlanner's output).
///
/// Walking the path, a cube is seeded at the first voxel outside the previous cube,
/// together with the voxel before it (which the previous cube holds), and grown one voxel
/// layer per face in turn until every face touches a blocked voxel, the map edge or
/// max_box_size. Seeding with both voxels makes consecutive cubes share at least a voxel
/// of volume around a path point. Cubes contained in a neighbour are then dropped.
CorridorResult buildCorridor(const map::VoxelGrid& grid, const std::vector<map::VoxelIndex>& path_voxels,
                             const CorridorOptions& options = {});

}  // namespace quadtrack::planning
