#include "mavlink/udp_link.hpp"

#include <arpa/inet.h>
#include <netdb.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>

#include <fmt/format.h>

namespace quadtrack::mavlink {
namespace {

// The IPv4 address of a host name or numeric address; false when it has none.
bool resolve(const std::string& host, in_addr* address) {
  if (inet_pton(AF_INET, host.c_str(), address) == 1) return true;
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_DGRAM;
  addrinfo* found = nullptr;
  if (getaddrinfo(host.c_str(), nullptr, &hints, &found) != 0 || found == nullptr) return false;
  *address = reinterpret_cast<sockaddr_in*>(found->ai_addr)->sin_addr;
  freeaddrinfo(found);
  return true;
}

}  // namespace

std::optional<UdpEndpoint> parseMavlinkUrl(const std::string& url, std::string* error) {
  UdpEndpoint endpoint;
  std::string rest;
  if (url.rfind("udp://", 0) == 0) {
    rest = url.substr(6);
  } else if (url.rfind("udpin://", 0) == 0) {
    rest = url.substr(8);
    endpoint.listen = true;
  } else {
    *error = "--mavlink: expected udp://HOST:PORT or udpin://[HOST]:PORT, got '" + url + "'";
    return std::nullopt;
  }
  const std::size_t colon = rest.rfind(':');
  if (colon == std::string::npos) {
    *error = "--mavlink: '" + url + "' has no :PORT";
    return std::nullopt;
  }
  endpoint.host = rest.substr(0, colon);
  const std::string port = rest.substr(colon + 1);
  unsigned value = 0;
  const auto [end, code] = std::from_chars(port.data(), port.data() + port.size(), value);
  // udpin may take port 0: the system picks a free one (UdpLink::localPort tells which).
  const unsigned lowest = endpoint.listen ? 0 : 1;
  if (code != std::errc() || end != port.data() + port.size() || value < lowest || value > 65535) {
    *error = fmt::format("--mavlink: the port of '{}' must be a number in {}..65535", url, lowest);
    return std::nullopt;
  }
  endpoint.port = static_cast<std::uint16_t>(value);
  if (!endpoint.listen && endpoint.host.empty()) {
    *error = "--mavlink: udp:// needs the HOST to send to ('" + url + "'); udpin:// listens";
    return std::nullopt;
  }
  return endpoint;
}

UdpLink::UdpLink(int socket, bool listen) : socket_(socket), listen_(listen), has_peer_(!listen), peer_(sizeof(sockaddr_in), 0) {}

UdpLink::~UdpLink() {
  if (socket_ >= 0) ::close(socket_);
}

std::unique_ptr<UdpLink> UdpLink::open(const UdpEndpoint& endpoint, std::string* error) {
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(endpoint.port);
  if (endpoint.host.empty()) {
    address.sin_addr.s_addr = htonl(INADDR_ANY);
  } else if (!resolve(endpoint.host, &address.sin_addr)) {
    *error = "--mavlink: cannot resolve host '" + endpoint.host + "'";
    return nullptr;
  }
  const int fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd < 0) {
    *error = std::string("--mavlink: socket: ") + std::strerror(errno);
    return nullptr;
  }
  std::unique_ptr<UdpLink> link(new UdpLink(fd, endpoint.listen));
  if (endpoint.listen) {
    // No SO_REUSEADDR: a second listener on the port would silently take its datagrams.
    if (::bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof(address)) != 0) {
      *error = "--mavlink: cannot listen on port " + std::to_string(endpoint.port) + ": " + std::strerror(errno);
      return nullptr;
    }
  } else {
    std::memcpy(link->peer_.data(), &address, sizeof(address));
  }
  return link;
}

bool UdpLink::send(std::span<const std::uint8_t> datagram) {
  if (!has_peer_) return false;
  const ssize_t sent = ::sendto(socket_, datagram.data(), datagram.size(), 0, reinterpret_cast<const sockaddr*>(peer_.data()),
                                sizeof(sockaddr_in));
  return sent == static_cast<ssize_t>(datagram.size());
}

std::vector<std::uint8_t> UdpLink::receive(double timeout_s) {
  pollfd ready{socket_, POLLIN, 0};
  const int timeout_ms = timeout_s > 0.0 ? static_cast<int>(std::ceil(timeout_s * 1000.0)) : 0;
  if (::poll(&ready, 1, timeout_ms) <= 0 || (ready.revents & POLLIN) == 0) return {};
  std::vector<std::uint8_t> datagram(65536);
  sockaddr_in from{};
  socklen_t from_length = sizeof(from);
  const ssize_t size = ::recvfrom(socket_, datagram.data(), datagram.size(), 0, reinterpret_cast<sockaddr*>(&from), &from_length);
  if (size <= 0) return {};
  datagram.resize(static_cast<std::size_t>(size));
  // udpin answers whoever sent last; udp:// keeps the peer it was given.
  if (listen_) {
    std::memcpy(peer_.data(), &from, sizeof(from));
    has_peer_ = true;
  }
  return datagram;
}

std::uint16_t UdpLink::localPort() const {
  sockaddr_in local{};
  socklen_t length = sizeof(local);
  if (::getsockname(socket_, reinterpret_cast<sockaddr*>(&local), &length) != 0) return 0;
  return ntohs(local.sin_port);
}

}  // namespace quadtrack::mavlink
