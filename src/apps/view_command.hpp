#pragma once
// `quadtrack view RUN_DIR`: the run's replay page in a browser, served on 127.0.0.1 until
// Ctrl-C, or written as one self-contained HTML file (--export) that opens from disk.
// `quadtrack view CAMPAIGN_DIR`: the campaign's index (its runs, sortable, with their figures)
// served with every run's replay page, or exported with links to the replays on disk.

#include <cstdint>
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

namespace quadtrack::apps {

/// Command-line values of `quadtrack view`.
struct ViewCommandOptions {
  std::string folder;                      ///< a `quadtrack run --out` or `quadtrack campaign --out` folder
  std::uint16_t port = 8765;                ///< 0: a free port
  std::optional<std::string> export_path;  ///< write the page here instead of serving it
};

/// Adds the `view` subcommand to app; options are written into `options`.
CLI::App* addViewCommand(CLI::App& app, ViewCommandOptions& options);

/// Runs the command: 0 when the page was written or the server stopped on a signal. Throws
/// common::InputError for a folder that is not a run's, a missing viewer build, a port
/// that cannot be listened on, or an export file that cannot be written.
int runViewCommand(const ViewCommandOptions& options);

}  // namespace quadtrack::apps
