#include "apps/planning_map.hpp"

#include "map/pcd_io.hpp"

namespace quadtrack::apps {

map::VoxelGrid buildPlanningMap(const scenario::Scenario& scenario) {
  map::VoxelGrid grid(scenario.world.bounds, scenario.world.resolution);
  for (const common::AxisBox& box : scenario.world.obstacles) grid.addBox(box);
  if (scenario.world.pointcloud_path) grid.addPoints(map::readPcdFile(*scenario.world.pointcloud_path).points);
  grid.inflate(scenario.uav.radius);
  return grid;
}

}  // namespace quadtrack::apps
