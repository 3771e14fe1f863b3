#include "support/reference_dijkstra.hpp"

#include <functional>
#include <limits>
#include <queue>
#include <utility>
#include <vector>

namespace quadtrack::test {

bool isStepFree(const map::VoxelGrid& grid, const map::VoxelIndex& a, const map::VoxelIndex& b) {
  const map::VoxelIndex lo = a.cwiseMin(b);
  const map::VoxelIndex hi = a.cwiseMax(b);
  if ((hi - lo).maxCoeff() > 1) return false;
  return grid.isRangeFree(lo, hi);
}

double referenceShortestPathCost(const map::VoxelGrid& grid, const map::VoxelIndex& start, const map::VoxelIndex& goal) {
  constexpr double kInfinity = std::numeric_limits<double>::infinity();
  if (!grid.isFree(start) || !grid.isFree(goal)) return kInfinity;
  std::vector<double> distance(grid.voxelCount(), kInfinity);
  using Item = std::pair<double, std::size_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  distance[grid.linearIndex(start)] = 0.0;
  queue.push({0.0, grid.linearIndex(start)});
  while (!queue.empty()) {
    const auto [d, node] = queue.top();
    queue.pop();
    if (d > distance[node]) continue;
    const map::VoxelIndex voxel = grid.fromLinear(node);
    if (voxel == goal) return d;
    for (int dz = -1; dz <= 1; ++dz) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dx = -1; dx <= 1; ++dx) {
          const map::VoxelIndex next = voxel + map::VoxelIndex(dx, dy, dz);
          if (next == voxel || !isStepFree(grid, voxel, next)) continue;
          const double candidate = d + grid.resolution() * (next - voxel).cast<double>().norm();
          const std::size_t next_node = grid.linearIndex(next);
          if (candidate < distance[next_node]) {
            distance[next_node] = candidate;
            queue.push({candidate, next_node});
          }
        }
      }
    }
  }
  return kInfinity;
}

}  // namespace quadtrack::test
