#pragma once
// `quadtrack convert IN OUT`: moves a dataset between the field's containers in one command:
// an ASL folder or a ROS 1 bag into a bag or an ASL folder (images, IMU, ground truth, and
// the calibration as sensor.yaml or Kalibr files), or a trajectory (a TUM file, EuRoC's
// ground-truth CSV, an ASL folder's ground truth, a bag's pose topic, a run.mcap's frame)
// into a TUM file.

#include <string>

#include <CLI/CLI.hpp>

#include "apps/dataset_input.hpp"

namespace quadtrack::apps {

/// Command-line values of `quadtrack convert`.
struct ConvertCommandOptions {
  DatasetInputOptions input;  ///< IN, its calibration and topics
  std::string output;         ///< OUT: .bag, .tum, or an ASL folder
  std::string frame = "body_estimate";  ///< --frame: a run.mcap's /tf child frame to write as TUM
};

/// Adds the `convert` subcommand to app; options are written into `options`.
CLI::App* addConvertCommand(CLI::App& app, ConvertCommandOptions& options);

/// Runs the command: 0 written. Throws common::InputError for bad input.
int runConvertCommand(const ConvertCommandOptions& options);

}  // namespace quadtrack::apps
