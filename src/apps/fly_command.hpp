#pragma once
// `quadtrack fly`: the companion computer. Runs the tracking stack of `run` (target
// estimation, planner, the loop's reference and estimate) against a vehicle on a MAVLink
// link, `quadtrack sitl` or PX4 (apps/mavlink_vehicle.hpp): the cameras and the IMU are
// rendered from the truth the vehicle sends, the vehicle's own loops follow the setpoints.
// Writes run's output plus companion.tlog. Ctrl-C (or the end) asks the vehicle to hold.

#include <string>

#include <CLI/CLI.hpp>

#include "apps/link_options.hpp"
#include "apps/run_command.hpp"

namespace quadtrack::apps {

/// Command-line values of `quadtrack fly`: run's, and the link's.
struct FlyCommandOptions {
  RunCommandOptions run;
  LinkCommandOptions link{"udp://127.0.0.1:14580"};  ///< the vehicle (PX4's offboard port)
  double connect_timeout_s = 10.0;
};

/// Adds the `fly` subcommand to app; options are written into `options`.
CLI::App* addFlyCommand(CLI::App& app, FlyCommandOptions& options);

/// Flies until the duration or Ctrl-C: as runRunCommand; throws common::InputError for
/// bad input and when no vehicle answers on the link.
int runFlyCommand(const FlyCommandOptions& options);

}  // namespace quadtrack::apps
