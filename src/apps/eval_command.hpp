#pragma once
// `quadtrack eval`: the accuracy of an estimated trajectory against ground truth (ATE after
// alignment, rotation error, relative error over fixed distances), from TUM files or
// EuRoC ground truth.

#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace quadtrack::apps {

/// Command-line values of `quadtrack eval`.
struct EvalCommandOptions {
  std::string estimate_path;
  std::string ground_truth_path;
  std::string align = "posyaw";              ///< se3 | sim3 | posyaw | none
  double max_time_difference_s = 0.01;
  std::vector<double> relative_distances_m;  ///< empty: 10–50 % of the path length
  std::optional<std::string> json_path;
};

/// Adds the `eval` subcommand to app; options are written into `options`.
CLI::App* addEvalCommand(CLI::App& app, EvalCommandOptions& options);

/// Runs the command: 0 evaluated, 1 when the trajectories do not allow it (too few poses
/// matched in time, degenerate geometry). Throws common::InputError for unreadable or
/// malformed files and bad options.
int runEvalCommand(const EvalCommandOptions& options);

}  // namespace quadtrack::apps
