#pragma once
// MAVLink over UDP, one frame or more per datagram, as PX4, MAVSDK and QGroundControl
// speak it. Two ways to meet the other end:
//   udp://HOST:PORT      send to HOST:PORT from an ephemeral port, and read its answers
//                        (quadtrack fly against quadtrack sitl, or PX4's offboard port 14580);
//   udpin://[HOST]:PORT  listen on PORT (of HOST's interface, all when empty; 0: any free
//                        port) and answer whoever sent last (quadtrack sitl; fly against
//                        PX4 SITL, which sends to 14540).

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace quadtrack::mavlink {

/// Where a link sends and listens.
struct UdpEndpoint {
  std::string host;        ///< numeric IPv4 address or name; "" with listen: every interface
  std::uint16_t port = 0;
  bool listen = false;     ///< udpin: bind the port and answer the last sender
};

/// The endpoint of a --mavlink URL; nullopt with *error naming what is wrong.
std::optional<UdpEndpoint> parseMavlinkUrl(const std::string& url, std::string* error);

/// A UDP socket for MAVLink datagrams (not copyable; closed on destruction).
class UdpLink {
 public:
  /// Opens the socket; nullptr with *error (the system's reason) when it cannot.
  static std::unique_ptr<UdpLink> open(const UdpEndpoint& endpoint, std::string* error);
  ~UdpLink();
  UdpLink(const UdpLink&) = delete;
  UdpLink& operator=(const UdpLink&) = delete;

  /// Sends one datagram to the peer; false when there is none yet (udpin before the first
  /// datagram) or the system refused it.
  bool send(std::span<const std::uint8_t> datagram);
  /// The next datagram, waiting at most timeout_s (0: only what is queued); empty when none.
  std::vector<std::uint8_t> receive(double timeout_s);
  /// The local port (the bound one, or the ephemeral one of udp://).
  std::uint16_t localPort() const;
  /// True once a peer is known (always for udp://).
  bool hasPeer() const { return has_peer_; }

 private:
  UdpLink(int socket, bool listen);

  int socket_ = -1;
  bool listen_ = false;
  bool has_peer_ = false;
  // sockaddr_in of the peer, as bytes (no system header in this one).
  std::vector<std::uint8_t> peer_;
};

}  // namespace quadtrack::mavlink
