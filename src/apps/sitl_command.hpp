#pragma once
// `quadtrack sitl`: the simulator as a PX4-like vehicle on a MAVLink link. It flies the
// scenario's quadrotor (system/simulated_vehicle.hpp) in real time, commanded by the
// offboard state machine of mavlink/offboard_state_machine.hpp, and streams what PX4 streams
// to an onboard computer, plus the simulated truth a simulator may send:
//   HEARTBEAT (1 Hz, a PX4 quadrotor with its custom mode), SYS_STATUS (1 Hz),
//   LOCAL_POSITION_NED and HIL_STATE_QUATERNION (every control step, 100 Hz),
//   ATTITUDE_QUATERNION and HIGHRES_IMU (50 Hz), COMMAND_ACK, TIMESYNC answers and
//   STATUSTEXT for every change of mode.
// It starts armed and holding at the scenario's start, as after a pilot's take-off, and
// flies on its true state (a perfect estimator). It writes vehicle.tlog and events.csv.

#include <optional>
#include <string>

#include <CLI/CLI.hpp>

#include "apps/link_options.hpp"

namespace quadtrack::apps {

/// Command-line values of `quadtrack sitl`.
struct SitlCommandOptions {
  std::string scenario = "paper_open_room";
  LinkCommandOptions link{"udpin://127.0.0.1:14580"};  ///< PX4's offboard port
  std::optional<std::string> out_folder;               ///< default runs/<scenario>-sitl-<UTC time>
  std::optional<double> duration;                      ///< s of flight; default until Ctrl-C
  double speed = 1.0;                                  ///< simulated seconds per wall-clock second
};

/// Adds the `sitl` subcommand to app; options are written into `options`.
CLI::App* addSitlCommand(CLI::App& app, SitlCommandOptions& options);

/// Runs the vehicle until the duration or Ctrl-C: 0, or 1 when the simulation diverged.
/// Throws common::InputError for bad input (scenario, --mavlink, a port it cannot bind).
int runSitlCommand(const SitlCommandOptions& options);

}  // namespace quadtrack::apps
