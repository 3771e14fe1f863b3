#pragma once
// `quadtrack generate KIND --seed N --out FILE.yaml`: a random world (worldgen) written as a
// scenario version 1 file that `quadtrack run` loads like any other.

#include <optional>
#include <string>

#include <CLI/CLI.hpp>

namespace quadtrack::apps {

/// Command-line values of `quadtrack generate`.
struct GenerateCommandOptions {
  std::string kind;                  ///< forest | walls | aisles | room
  std::uint64_t seed = 1;
  std::optional<std::string> out;    ///< default: stdout
  std::vector<double> speed = {0.2, 2.0};   ///< [min, max] m/s of the UGV
  std::vector<double> height = {0.8, 2.0};  ///< [min, max] m of the tracking height
};

/// Adds the `generate` subcommand to app; options are written into `options`.
CLI::App* addGenerateCommand(CLI::App& app, GenerateCommandOptions& options);

/// Generates and writes the world: 0 when written, 1 when no drivable world was found.
/// Throws common::InputError for bad options.
int runGenerateCommand(const GenerateCommandOptions& options);

}  // namespace quadtrack::apps
