#include "apps/fly_command.hpp"

#include <filesystem>

#include <fmt/format.h>

#include "apps/mavlink_vehicle.hpp"
#include "common/input_error.hpp"

namespace quadtrack::apps {

CLI::App* addFlyCommand(CLI::App& app, FlyCommandOptions& options) {
  CLI::App* command = app.add_subcommand("fly", "Track the UGV as the companion computer of a vehicle on a MAVLink link");
  command->footer("PX4 offboard: streams setpoints, then asks for OFFBOARD and arms; sends the estimate as ODOMETRY. "
                  "Writes run's output and companion.tlog; Ctrl-C or the end asks the vehicle to hold. Exit codes: 0 done "
                  "(also when the vehicle was lost: see events.csv), 1 the loop diverged, 2 bad input or no vehicle on the link.");
  addRunOptions(*command, options.run);
  addLinkOptions(*command, options.link, "The vehicle: udp://HOST:PORT, or udpin://[HOST]:PORT to listen");
  command->add_option("--connect-timeout", options.connect_timeout_s, "Seconds to wait for the vehicle")->capture_default_str();
  return command;
}

int runFlyCommand(const FlyCommandOptions& options) {
  std::string error;
  if (!mavlink::parseMavlinkUrl(options.link.mavlink, &error)) throw common::InputError(error);  // before the loop's set-up
  const VehicleFactory connect = [&](const scenario::Scenario& scenario, const system::TrackingLoopOptions&,
                                     const std::string& folder, const std::atomic<bool>* stop) -> std::unique_ptr<system::Vehicle> {
    std::filesystem::create_directories(folder);
    std::unique_ptr<mavlink::Connection> link = openLink(options.link, 1, mavlink::kCompIdOnboardComputer, scenario.seed + 1,
                                                         (std::filesystem::path(folder) / "companion.tlog").string());
    auto vehicle = std::make_unique<MavlinkVehicle>(std::move(link), scenario, stop, [](const std::string& event) {
      fmt::print("fly: {}\n", event);
      std::fflush(stdout);
    });
    std::string connect_error;
    if (!vehicle->connect(options.connect_timeout_s, &connect_error)) {
      throw common::InputError(fmt::format("--mavlink {}: {}", options.link.mavlink, connect_error));
    }
    return vehicle;
  };
  return runLoop(options.run, "-fly", connect);
}

}  // namespace quadtrack::apps
