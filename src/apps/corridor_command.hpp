#pragma once
// `quadtrack corridor`: A* and the flight corridor between two points of a scenario's map.

#include <optional>
#include <string>

#include <CLI/CLI.hpp>
#include <Eigen/Core>

#include "planning/astar.hpp"
#include "planning/corridor.hpp"

namespace quadtrack::apps {

/// Command-line values of `quadtrack corridor`.
struct CorridorCommandOptions {
  std::string scenario;               ///< file path or built-in name
  std::optional<std::string> from;    ///< "X,Y,Z"; default: the UAV start
  std::optional<std::string> to;      ///< "X,Y,Z"; default: the last waypoint plus the tracking offset
  std::optional<std::string> json_path;
  planning::AStarOptions astar;
  planning::CorridorOptions corridor;
};

/// Adds the `corridor` subcommand to app; options are written into `options`.
CLI::App* addCorridorCommand(CLI::App& app, CorridorCommandOptions& options);

/// Runs the command: 0 ok, 1 no path or no corridor. Throws common::InputError for bad input.
int runCorridorCommand(const CorridorCommandOptions& options);

}  // namespace quadtrack::apps
