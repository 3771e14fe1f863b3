#include "apps/fly_command.hpp"

#include <filesystem>

#include <fmt/format.h>

#include "apps/mavlink_vehicle.hpp"
#include "common/input_error.hpp"
#include "mavlink/connection.hpp"

namespace quadtrack::apps {

CLI::App* addFlyCommand(CLI::App& app, FlyCommandOptions& options) {
  CLI::App* command = app.add_subcommand("fly", "Track the UGV as the companion computer of a vehicle on a MAVLink link");
  command->footer("PX4 offboard: streams setpoints, then asks for OFFBOARD and arms; sends the estimate as ODOMETRY. "
                  "Writes run's output and companion.tlog; Ctrl-C or the end asks the vehicle to hold. Exit codes: 0 done, "
                  "2 bad input or no vehicle on the link.");
  addRunOptions(*command, options.run);
  command->add_option("--mavlink", options.mavlink, "The vehicle: udp://HOST:PORT, or udpin://[HOST]:PORT to listen")
      ->capture_default_str();
  command->add_option("--connect-timeout", options.connect_timeout_s, "Seconds to wait for the vehicle")->capture_default_str();
  command->add_option("--link-loss", options.link_loss, "Probability that a datagram is lost, each way")->capture_default_str();
  command->add_option("--link-delay", options.link_delay_ms, "Delay of every datagram, each way, ms")->capture_default_str();
  command->add_flag("--link-reorder", options.link_reorder, "Reorder datagrams (a random extra delay of up to the delay)");
  return command;
}

int runFlyCommand(const FlyCommandOptions& options) {
  std::string error;
  const std::optional<mavlink::UdpEndpoint> endpoint = mavlink::parseMavlinkUrl(options.mavlink, &error);
  if (!endpoint) throw common::InputError(error);
  const VehicleFactory connect = [&](const scenario::Scenario& scenario, const system::TrackingLoopOptions&,
                                     const std::string& folder) -> std::unique_ptr<system::Vehicle> {
    std::filesystem::create_directories(folder);
    mavlink::ConnectionOptions link_options;
    link_options.system_id = 1;
    link_options.component_id = mavlink::kCompIdOnboardComputer;
    link_options.impairment = {options.link_loss, options.link_delay_ms, options.link_reorder, scenario.seed + 1};
    link_options.tlog_path = (std::filesystem::path(folder) / "companion.tlog").string();
    std::string open_error;
    std::unique_ptr<mavlink::Connection> link = mavlink::Connection::open(*endpoint, link_options, &open_error);
    if (!link) throw common::InputError(open_error);
    auto vehicle = std::make_unique<MavlinkVehicle>(std::move(link), scenario, [](const std::string& event) {
      fmt::print("fly: {}\n", event);
      std::fflush(stdout);
    });
    std::string connect_error;
    if (!vehicle->connect(options.connect_timeout_s, &connect_error)) {
      throw common::InputError(fmt::format("--mavlink {}: {}", options.mavlink, connect_error));
    }
    return vehicle;
  };
  return runLoop(options.run, "-fly", connect);
}

}  // namespace quadtrack::apps
