#pragma once
// `quadtrack vio`: the stereo-inertial odometry over a EuRoC-format folder. Writes the body
// trajectory at the camera rate as TUM, prints the ATE when the folder has ground truth, and
// the mean and p99 time per stereo frame of the front and back end.

#include <optional>
#include <string>

#include <CLI/CLI.hpp>

namespace quadtrack::apps {

/// Command-line values of `quadtrack vio`.
struct VioCommandOptions {
  std::string dataset_path;
  std::optional<std::string> config_path;  ///< YAML with tracker/estimator options
  std::optional<std::string> output_path;  ///< TUM trajectory
  bool require_ground_truth = false;       ///< --gt: fail (exit 2) when the folder has none
  bool verbose = false;                    ///< a line per frame
};

/// Adds the `vio` subcommand to app; options are written into `options`.
CLI::App* addVioCommand(CLI::App& app, VioCommandOptions& options);

/// Runs the command: 0 done, 1 when the estimator never initialised or the evaluation
/// failed. Throws common::InputError for a bad dataset, configuration or output path.
int runVioCommand(const VioCommandOptions& options);

}  // namespace quadtrack::apps
