#pragma once
// `quadtrack run`: the main job. Flies the closed loop of a scenario (target estimation,
// planner, controller, simulator), writes the run output of the design into a folder as it
// goes, draws the paper's figures for the run and prints the summary.

#include <atomic>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "scenario/scenario.hpp"
#include "system/tracking_loop.hpp"
#include "system/vehicle.hpp"

namespace quadtrack::apps {

/// Command-line values of `quadtrack run`.
struct RunCommandOptions {
  std::string scenario = "paper_obstacles";  ///< file or built-in name
  std::optional<std::string> out_folder;     ///< default runs/<scenario>-<UTC time>
  std::string odometry = "vio";
  std::vector<double> odometry_noise;        ///< empty, or {position m, velocity m/s} white noise
  double odometry_drift = 0.0;               ///< m/√s random walk of the position
  std::string target = "tag";
  std::optional<double> duration;            ///< s; default the scenario's
  std::optional<std::uint64_t> seed;         ///< replaces the scenario's seed
  std::optional<std::string> faults_path;    ///< --faults: a file whose `faults:` section replaces the scenario's
  int threads = 2;                           ///< tag-camera rendering threads
  bool plots = true;
  bool mcap = true;                          ///< write run.mcap (Foxglove/Lichtblick replay)
  bool record_images = false;                ///< --record-images: the tag camera's JPEGs for the replay page
  double image_rate_hz = 1.0;                ///< --image-rate: images per simulated second
  std::optional<std::string> bag_path;  ///< --bag: record the sensors and estimates as a ROS 1 bag
  bool ros = false;                      ///< --ros: publish the sensors on a D435i's ROS 1 topics
  double ros_rate = 1.0;                 ///< --ros-rate: at most this factor of real time
  double ros_wait_s = 0.0;               ///< --ros-wait: wait for a subscriber before publishing
};

/// Adds the `run` subcommand to app; options are written into `options`.
CLI::App* addRunCommand(CLI::App& app, RunCommandOptions& options);
/// Adds run's options to a command (the commands that fly the loop share them).
void addRunOptions(CLI::App& command, RunCommandOptions& options);

/// Runs the command: 0 when the run completed (or was stopped by Ctrl-C with its output
/// written), 1 when the simulation diverged. Throws common::InputError for bad input.
int runRunCommand(const RunCommandOptions& options);

/// runs/<name>-<UTC time>: the default output folder of the commands.
std::string defaultRunFolder(const std::string& name);

/// Makes the vehicle a loop flies, once the scenario, the loop's options, the output folder
/// and the stop flag (Ctrl-C) are known (null: the simulator).
using VehicleFactory = std::function<std::unique_ptr<system::Vehicle>(
    const scenario::Scenario&, const system::TrackingLoopOptions&, const std::string& folder, const std::atomic<bool>* stop)>;

/// run's job with the vehicle the factory makes (none: the simulator), the default folder
/// runs/<scenario><folder_suffix>-<UTC time>.
int runLoop(const RunCommandOptions& options, const std::string& folder_suffix, const VehicleFactory& make_vehicle);

}  // namespace quadtrack::apps
