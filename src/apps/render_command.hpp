#pragma once
// `quadtrack render`: flies the UAV along a smooth excitation trajectory through the free
// space of a scenario (the UGV driving its path) and writes the simulated stereo images,
// IMU and ground truth as a EuRoC ASL dataset, or as a ROS 1 bag with Kalibr's calibration
// files beside it.

#include <optional>
#include <string>

#include <CLI/CLI.hpp>

namespace quadtrack::apps {

/// Command-line values of `quadtrack render`.
struct RenderCommandOptions {
  std::string scenario;
  std::string out_folder;          ///< ASL folder, or a .bag file
  std::optional<std::string> topics;  ///< a bag's topics (ros::BagTopics::parse), EuRoC's by default
  std::optional<double> duration;  ///< s; default the scenario's duration
  int threads = 2;                 ///< rendering threads (results do not depend on it)
};

/// Adds the `render` subcommand to app; options are written into `options`.
CLI::App* addRenderCommand(CLI::App& app, RenderCommandOptions& options);

/// Runs the command: 0 written. Throws common::InputError for bad input.
int runRenderCommand(const RenderCommandOptions& options);

}  // namespace quadtrack::apps
