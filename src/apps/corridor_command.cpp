#include "apps/corridor_command.hpp"

#include <chrono>
#include <cmath>
#include <iostream>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "apps/cli_parsing.hpp"
#include "system/planning_map.hpp"
#include "common/input_error.hpp"
#include "common/file_io.hpp"
#include "planning/corridor_json.hpp"
#include "scenario/scenario.hpp"

namespace quadtrack::apps {
namespace {

double millisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

std::string formatPoint(const Eigen::Vector3d& p) { return fmt::format("({:.2f}, {:.2f}, {:.2f})", p.x(), p.y(), p.z()); }

void printSummary(const scenario::Scenario& scenario, const map::VoxelGrid& grid, const planning::PathResult& path,
                  const planning::CorridorResult* corridor, double astar_ms, double corridor_ms) {
  fmt::print("{} ({}): map {} x {} x {} voxels at {} m, {} blocked for radius {} m\n", scenario.name, scenario.source,
             grid.dims().x(), grid.dims().y(), grid.dims().z(), grid.resolution(), grid.blockedCount(),
             grid.inflationRadius());
  if (!path.ok()) {
    fmt::print("no path: {} ({})\n", toString(path.status), path.message);
    return;
  }
  fmt::print("path {} -> {}: {} points, {:.2f} m, {} expansions, {:.3f} ms\n", formatPoint(path.start_world),
             formatPoint(path.goal_world), path.points_world.size(), path.cost, path.expansions, astar_ms);
  if (!path.message.empty()) fmt::print("  note: {}\n", path.message);
  if (corridor == nullptr) return;
  if (!corridor->ok()) {
    fmt::print("no corridor: {} ({})\n", toString(corridor->status), corridor->message);
    return;
  }
  fmt::print("corridor: {} cubes, {:.3f} ms\n", corridor->corridor.boxes.size(), corridor_ms);
  for (std::size_t k = 0; k < corridor->corridor.boxes.size(); ++k) {
    const planning::CorridorBox& box = corridor->corridor.boxes[k];
    fmt::print("  cube {:2}: {} .. {}  path points {}..{}\n", k, formatPoint(box.box.min), formatPoint(box.box.max),
               box.path_begin, box.path_end - 1);
  }
}

}  // namespace

CLI::App* addCorridorCommand(CLI::App& app, CorridorCommandOptions& options) {
  CLI::App* command = app.add_subcommand(
      "corridor", "Search the A* path and grow the safe flight corridor between two points of a scenario's map");
  command->footer("Prints a summary of the path and the cubes. Exit codes: 0 corridor found, 1 no path (the JSON "
                  "says why), 2 bad input.");
  command->add_option("scenario", options.scenario, "Scenario file, or the name of a built-in scenario")->required();
  command->add_option("--from", options.from, "Start point X,Y,Z in m (default: the UAV start of the scenario)");
  command->add_option("--to", options.to,
                      "Goal point X,Y,Z in m (default: the target's last waypoint plus the tracking offset)");
  command->add_option("--json", options.json_path, "Write path, boxes, timings and status to this JSON file");
  command->add_option("--max-box-size", options.corridor.max_box_size, "Longest edge of a corridor cube, m")
      ->capture_default_str();
  command->add_option("--max-expansions", options.astar.max_expansions, "A* node budget")->capture_default_str();
  command->add_option("--endpoint-radius", options.astar.endpoint_search_radius,
                      "How far a blocked start or goal may be moved to a free voxel, m")
      ->capture_default_str();
  return command;
}

int runCorridorCommand(const CorridorCommandOptions& options) {
  std::string error;
  if (!options.astar.isValid(&error) || !options.corridor.isValid(&error)) throw common::InputError(error);
  const scenario::Scenario scenario = scenario::resolveScenario(options.scenario);
  const Eigen::Vector3d from = options.from ? parsePoint(*options.from, "--from") : scenario.uav.start_position;
  const Eigen::Vector3d to = options.to ? parsePoint(*options.to, "--to") : scenario::trackingGoal(scenario);
  const map::VoxelGrid grid = system::buildPlanningMap(scenario);

  planning::AStarPlanner astar(options.astar);
  auto start = std::chrono::steady_clock::now();
  const planning::PathResult path = astar.search(grid, from, to);
  const double astar_ms = millisecondsSince(start);
  if (path.status == planning::PathStatus::kStartOutsideMap) {
    throw common::InputError(fmt::format("{}: {}", options.from ? "--from" : "uav.start.position", path.message));
  }
  if (path.status == planning::PathStatus::kGoalOutsideMap) {
    throw common::InputError(fmt::format(
        "{}: {}", options.to ? "--to" : "the default goal (last target waypoint plus tracking.offset)", path.message));
  }

  std::optional<planning::CorridorResult> corridor;
  double corridor_ms = 0.0;
  if (path.ok()) {
    start = std::chrono::steady_clock::now();
    corridor = planning::buildCorridor(grid, path.voxels, options.corridor);
    corridor_ms = millisecondsSince(start);
  }
  printSummary(scenario, grid, path, corridor ? &*corridor : nullptr, astar_ms, corridor_ms);

  const bool ok = path.ok() && corridor && corridor->ok();
  if (options.json_path) {
    nlohmann::json output;
    output["scenario"] = scenario.name;
    output["status"] = !path.ok() ? toString(path.status) : toString(corridor->status);
    output["message"] = !path.ok() ? path.message : (corridor->ok() ? path.message : corridor->message);
    output["from"] = {from.x(), from.y(), from.z()};
    output["to"] = {to.x(), to.y(), to.z()};
    output["start_moved"] = path.start_moved;
    output["goal_moved"] = path.goal_moved;
    output["path"] = planning::pointsToJson(path.points_world);
    output["path_cost"] = path.cost;
    output["astar_expansions"] = path.expansions;
    output["boxes"] = ok ? planning::corridorToJson(corridor->corridor) : nlohmann::json::array();
    output["timing_ms"] = {{"astar", astar_ms}, {"corridor", corridor_ms}};
    common::writeFileAtomic(*options.json_path, output.dump(2) + "\n");
  }
  return ok ? 0 : 1;
}

}  // namespace quadtrack::apps
