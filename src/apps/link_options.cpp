#include "apps/link_options.hpp"

#include "common/input_error.hpp"

namespace quadtrack::apps {

void addLinkOptions(CLI::App& command, LinkCommandOptions& options, const std::string& mavlink_help) {
  command.add_option("--mavlink", options.mavlink, mavlink_help)->capture_default_str();
  command.add_option("--link-loss", options.link_loss, "Probability that a datagram is lost, each way")->capture_default_str();
  command.add_option("--link-delay", options.link_delay_ms, "Delay of every datagram, each way, ms")->capture_default_str();
  command.add_flag("--link-reorder", options.link_reorder, "Reorder datagrams (a random extra delay of up to the delay)");
}

std::unique_ptr<mavlink::Connection> openLink(const LinkCommandOptions& options, std::uint8_t system_id,
                                              std::uint8_t component_id, std::uint64_t seed, const std::string& tlog_path,
                                              mavlink::UdpEndpoint* endpoint_out) {
  std::string error;
  const std::optional<mavlink::UdpEndpoint> endpoint = mavlink::parseMavlinkUrl(options.mavlink, &error);
  if (!endpoint) throw common::InputError(error);
  mavlink::ConnectionOptions link;
  link.system_id = system_id;
  link.component_id = component_id;
  link.impairment = {options.link_loss, options.link_delay_ms, options.link_reorder, seed};
  link.tlog_path = tlog_path;
  std::unique_ptr<mavlink::Connection> connection = mavlink::Connection::open(*endpoint, link, &error);
  if (!connection) throw common::InputError(error);
  if (endpoint_out != nullptr) *endpoint_out = *endpoint;
  return connection;
}

}  // namespace quadtrack::apps
