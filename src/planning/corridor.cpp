#include "planning/corridor.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "common/validation.hpp"

namespace quadtrack::planning {
namespace {

using map::VoxelIndex;

bool rangeContains(const VoxelIndex& lo, const VoxelIndex& hi, const VoxelIndex& v) {
  return (v.array() >= lo.array()).all() && (v.array() <= hi.array()).all();
}

// Grows [lo, hi] face by face, one layer at a time in turn, so that the cube stays
// balanced around its seed instead of running along the first free axis.
void growBox(const map::VoxelGrid& grid, int max_voxels, VoxelIndex& lo, VoxelIndex& hi) {
  bool grew = true;
  while (grew) {
    grew = false;
    for (int axis = 0; axis < 3; ++axis) {
      for (const int direction : {-1, 1}) {
        if (hi[axis] - lo[axis] + 1 >= max_voxels) continue;
        VoxelIndex layer_lo = lo;
        VoxelIndex layer_hi = hi;
        const int layer = direction < 0 ? lo[axis] - 1 : hi[axis] + 1;
        layer_lo[axis] = layer;
        layer_hi[axis] = layer;
        if (!grid.isRangeFree(layer_lo, layer_hi)) continue;
        (direction < 0 ? lo : hi)[axis] = layer;
        grew = true;
      }
    }
  }
}

// Drops cubes held by a neighbour, handing their path piece to it. The neighbour still
// overlaps the cube on the other side, since the dropped cube's overlap lies inside it.
void removeContainedBoxes(std::vector<CorridorBox>& boxes) {
  bool removed = true;
  while (removed) {
    removed = false;
    for (std::size_t k = 0; k < boxes.size() && boxes.size() > 1; ++k) {
      const CorridorBox& box = boxes[k];
      if (k > 0 && rangeContains(boxes[k - 1].lo, boxes[k - 1].hi, box.lo) &&
          rangeContains(boxes[k - 1].lo, boxes[k - 1].hi, box.hi)) {
        boxes[k - 1].path_end = box.path_end;
      } else if (k + 1 < boxes.size() && rangeContains(boxes[k + 1].lo, boxes[k + 1].hi, box.lo) &&
                 rangeContains(boxes[k + 1].lo, boxes[k + 1].hi, box.hi)) {
        boxes[k + 1].path_begin = box.path_begin;
      } else {
        continue;
      }
      boxes.erase(boxes.begin() + static_cast<std::ptrdiff_t>(k));
      removed = true;
      break;
    }
  }
}

}  // namespace

bool CorridorOptions::isValid(std::string* error) const {
  if (std::isfinite(max_box_size) && max_box_size > 0.0) return true;
  return common::reportInvalid(error, "corridor.max_box_size must be a finite number greater than 0");
}

const char* toString(CorridorStatus status) {
  switch (status) {
    case CorridorStatus::kOk: return "ok";
    case CorridorStatus::kInvalidInput: return "invalid_input";
    case CorridorStatus::kPathBlocked: return "path_blocked";
  }
  return "unknown";
}

CorridorResult buildCorridor(const map::VoxelGrid& grid, const std::vector<VoxelIndex>& path_voxels,
                             const CorridorOptions& options) {
  CorridorResult result;
  if (!options.isValid(&result.message)) return result;
  if (path_voxels.empty()) {
    result.message = "the path is empty";
    return result;
  }
  for (std::size_t i = 0; i < path_voxels.size(); ++i) {
    if (!grid.isFree(path_voxels[i])) {
      result.status = CorridorStatus::kPathBlocked;
      result.message = fmt::format("path voxel {} is not free", i);
      return result;
    }
    if (i > 0 && (path_voxels[i] - path_voxels[i - 1]).cwiseAbs().maxCoeff() > 1) {
      result.message = fmt::format("path voxels {} and {} are not neighbours", i - 1, i);
      return result;
    }
  }

  // Clamped in double before the cast: no cube grows beyond the grid anyway.
  const double limit = std::floor(options.max_box_size / grid.resolution() + 1e-9);
  const int max_voxels = static_cast<int>(std::clamp(limit, 1.0, static_cast<double>(grid.dims().maxCoeff())));
  std::vector<CorridorBox>& boxes = result.corridor.boxes;
  for (std::size_t i = 0; i < path_voxels.size(); ++i) {
    if (!boxes.empty() && rangeContains(boxes.back().lo, boxes.back().hi, path_voxels[i])) continue;
    CorridorBox box;
    box.lo = path_voxels[i];
    box.hi = path_voxels[i];
    if (i > 0) {
      box.lo = box.lo.cwiseMin(path_voxels[i - 1]);
      box.hi = box.hi.cwiseMax(path_voxels[i - 1]);
      if (!grid.isRangeFree(box.lo, box.hi)) {
        result.status = CorridorStatus::kPathBlocked;
        result.message = fmt::format("the step from path voxel {} to {} cuts a blocked corner", i - 1, i);
        result.corridor.boxes.clear();
        return result;
      }
      boxes.back().path_end = i;
    }
    growBox(grid, max_voxels, box.lo, box.hi);
    box.path_begin = i;
    boxes.push_back(box);
  }
  boxes.back().path_end = path_voxels.size();
  removeContainedBoxes(boxes);
  for (CorridorBox& box : boxes) box.box = grid.rangeBox(box.lo, box.hi);
  result.status = CorridorStatus::kOk;
  return result;
}

}  // namespace quadtrack::planning
