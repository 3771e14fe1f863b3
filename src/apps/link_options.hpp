#pragma once
// The link options `sitl` and `fly` share: where the other end is and how bad the radio is.

#include <cstdint>
#include <string>

#include <CLI/CLI.hpp>

#include "mavlink/connection.hpp"

namespace quadtrack::apps {

/// --mavlink and the --link-* options.
struct LinkCommandOptions {
  std::string mavlink;  ///< udp://HOST:PORT or udpin://[HOST]:PORT
  double link_loss = 0.0;
  double link_delay_ms = 0.0;
  bool link_reorder = false;
};

/// Adds them to a command; `mavlink_help` says what --mavlink names for it.
void addLinkOptions(CLI::App& command, LinkCommandOptions& options, const std::string& mavlink_help);

/// A link end for them (ids, impairment seeded with `seed`, the .tlog at tlog_path); throws
/// common::InputError naming --mavlink or the option at fault.
std::unique_ptr<mavlink::Connection> openLink(const LinkCommandOptions& options, std::uint8_t system_id,
                                              std::uint8_t component_id, std::uint64_t seed, const std::string& tlog_path,
                                              mavlink::UdpEndpoint* endpoint_out = nullptr);

}  // namespace quadtrack::apps
