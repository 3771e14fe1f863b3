#pragma once
// One end of a MAVLink link over UDP, as a companion or a vehicle holds it: messages out
// with this end's system and component ids and its sequence numbers, frames in parsed,
// everything in both directions logged to a .tlog, and an optional impairment (loss,
// delay, reordering) on both directions, so that one end alone can stage a bad radio.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mavlink/codec.hpp"
#include "mavlink/frame.hpp"
#include "mavlink/link_impairment.hpp"
#include "mavlink/tlog.hpp"
#include "mavlink/udp_link.hpp"

namespace quadtrack::mavlink {

/// Who this end is and how its link behaves.
struct ConnectionOptions {
  std::uint8_t system_id = 1;
  std::uint8_t component_id = 1;
  LinkImpairmentOptions impairment;
  std::string tlog_path;  ///< "" writes no log
};

/// Counts of a connection's life.
struct ConnectionStats {
  std::uint64_t frames_sent = 0;
  std::uint64_t send_failures = 0;  ///< datagrams the system refused, or sent before a peer was known
  std::uint64_t log_failures = 0;   ///< frames the .tlog could not take (a full disk)
  ParserStats parser;
  LinkImpairmentStats outgoing;
  LinkImpairmentStats incoming;
};

/// A MAVLink link; times are seconds of one monotonic clock the caller keeps.
class Connection {
 public:
  /// Opens the socket and the log; nullptr with *error naming what failed.
  static std::unique_ptr<Connection> open(const UdpEndpoint& endpoint, const ConnectionOptions& options, std::string* error);

  /// Sends a message now (through the impairment; a delayed one leaves in a later call).
  template <typename Message>
  void send(const Message& message, double now_s) {
    FrameHeader header{sequence_++, options_.system_id, options_.component_id};
    sendFrame(encodeMessage(message, header, catalog_), now_s);
  }
  /// The frames that arrived by now_s, waiting up to timeout_s for the first datagram; also
  /// releases outgoing datagrams whose delay is over.
  std::vector<Frame> poll(double now_s, double timeout_s);

  const MessageCatalog& catalog() const { return catalog_; }
  ConnectionStats stats() const;
  bool hasPeer() const { return link_->hasPeer(); }
  /// This end's ids, as its frames carry them.
  std::uint8_t systemId() const { return options_.system_id; }
  std::uint8_t componentId() const { return options_.component_id; }
  std::uint16_t localPort() const { return link_->localPort(); }

 private:
  Connection(std::unique_ptr<UdpLink> link, std::unique_ptr<TlogWriter> tlog, const ConnectionOptions& options);
  void sendFrame(std::vector<std::uint8_t> frame, double now_s);
  void flushOutgoing(double now_s);
  void log(std::span<const std::uint8_t> frame);

  ConnectionOptions options_;
  MessageCatalog catalog_;
  std::unique_ptr<UdpLink> link_;
  std::unique_ptr<TlogWriter> tlog_;
  FrameParser parser_;
  LinkImpairment outgoing_;
  LinkImpairment incoming_;
  std::uint8_t sequence_ = 0;
  std::uint64_t frames_sent_ = 0;
  std::uint64_t send_failures_ = 0;
  std::uint64_t log_failures_ = 0;
};

}  // namespace quadtrack::mavlink
