#pragma once
// `quadtrack vio`: the stereo-inertial odometry over a EuRoC ASL folder or a ROS 1 bag
// (with Kalibr calibration files). Writes the body trajectory at the camera rate as TUM,
// prints the ATE when there is ground truth (the dataset's, a bag topic's or a file's), and
// the mean and p99 time per stereo frame of the front and back end.

#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "apps/dataset_input.hpp"

namespace quadtrack::apps {

/// Command-line values of `quadtrack vio`.
struct VioCommandOptions {
  DatasetInputOptions input;              ///< the folder or bag, its calibration and topics
  std::optional<std::string> config_path;  ///< YAML with tracker/estimator options
  std::optional<std::string> output_path;  ///< TUM trajectory
  /// --gt: "" requires the dataset's ground truth (exit 2 when it has none); a path reads
  /// the ground truth from that file (TUM, EuRoC data.csv or ASL folder) instead.
  std::optional<std::string> ground_truth;
  bool verbose = false;                    ///< a line per frame
};

/// Adds the `vio` subcommand to app; options are written into `options`.
CLI::App* addVioCommand(CLI::App& app, VioCommandOptions& options);

/// Runs the command: 0 done, 1 when the estimator never initialised or the evaluation
/// failed. Throws common::InputError for a bad dataset, configuration or output path.
int runVioCommand(const VioCommandOptions& options);

}  // namespace quadtrack::apps
