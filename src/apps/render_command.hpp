#pragma once
// `quadtrack render`: flies the UAV along a smooth excitation trajectory through the free
// space of a scenario (the UGV driving its path) and writes the simulated stereo images,
// IMU and ground truth as a EuRoC ASL dataset.

#include <optional>
#include <string>

#include <CLI/CLI.hpp>

namespace quadtrack::apps {

/// Command-line values of `quadtrack render`.
struct RenderCommandOptions {
  std::string scenario;
  std::string out_folder;
  std::optional<double> duration;  ///< s; default the scenario's duration
  int threads = 2;                 ///< rendering threads (results do not depend on it)
};

/// Adds the `render` subcommand to app; options are written into `options`.
CLI::App* addRenderCommand(CLI::App& app, RenderCommandOptions& options);

/// Runs the command: 0 written. Throws common::InputError for bad input.
int runRenderCommand(const RenderCommandOptions& options);

}  // namespace quadtrack::apps
