#include "viewer/page_server.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>

#include <fmt/format.h>

#include "common/input_error.hpp"

namespace quadtrack::viewer {
namespace {

// Closes its descriptor when it goes.
struct Socket {
  int fd = -1;
  explicit Socket(int descriptor) : fd(descriptor) {}
  Socket(const Socket&) = delete;
  Socket& operator=(const Socket&) = delete;
  ~Socket() {
    if (fd >= 0) ::close(fd);
  }
};

using Clock = std::chrono::steady_clock;

// Sends all of `bytes` on the non-blocking `fd`, giving up when the browser went away, when
// `stop` is set, or after 30 s (a client that stopped reading): one client never holds the
// server, and Ctrl-C is answered within 100 ms.
void sendAll(int fd, const std::string& bytes, const std::atomic<bool>& stop) {
  const Clock::time_point deadline = Clock::now() + std::chrono::seconds(30);
  std::size_t sent = 0;
  while (sent < bytes.size() && !stop.load() && Clock::now() < deadline) {
    pollfd ready{fd, POLLOUT, 0};
    if (::poll(&ready, 1, 100) <= 0) continue;
    const ssize_t n = ::send(fd, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)) continue;
    if (n <= 0) return;  // the browser went away: nothing to tell
    sent += static_cast<std::size_t>(n);
  }
}

// Reads the request's head (enough to route: GET / or anything else) within 2 s in all.
std::string requestLine(int fd, const std::atomic<bool>& stop) {
  const Clock::time_point deadline = Clock::now() + std::chrono::seconds(2);
  std::string request;
  char buffer[4096];
  while (request.find("\r\n\r\n") == std::string::npos && request.size() < 65536 && !stop.load() &&
         Clock::now() < deadline) {
    pollfd ready{fd, POLLIN, 0};
    if (::poll(&ready, 1, 100) <= 0) continue;
    const ssize_t n = ::recv(fd, buffer, sizeof(buffer), 0);
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)) continue;
    if (n <= 0) break;
    request.append(buffer, static_cast<std::size_t>(n));
  }
  return request.substr(0, request.find("\r\n"));
}

// The path of a GET request line ("GET /runs/x/ HTTP/1.1"), without its query; empty for
// anything else.
std::string requestPath(const std::string& line) {
  if (line.rfind("GET ", 0) != 0) return "";
  const std::size_t end = line.find(' ', 4);
  const std::string target = line.substr(4, end == std::string::npos ? std::string::npos : end - 4);
  return target.substr(0, target.find('?'));
}

void answer(int fd, const SiteFiles& files, const std::atomic<bool>& stop) {
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL, 0) | O_NONBLOCK);
  const std::string path = requestPath(requestLine(fd, stop));
  std::optional<ServedFile> file;
  std::string status = "200 OK";
  try {
    if (!path.empty()) file = files(path);
    if (!file) status = "404 Not Found", file = ServedFile{"not found\n", "text/plain"};
  } catch (const std::exception& error) {  // a run the page cannot show (InputError), a file system error, memory
    status = "500 Internal Server Error", file = ServedFile{std::string(error.what()) + "\n", "text/plain; charset=utf-8"};
  }
  const std::string head = fmt::format(
      "HTTP/1.1 {}\r\nContent-Type: {}\r\nContent-Length: {}\r\nCache-Control: no-store\r\nConnection: close\r\n\r\n",
      status, file->content_type, file->body.size());
  sendAll(fd, head + file->body, stop);
}

}  // namespace

void servePage(const std::string& html, std::uint16_t port, const std::atomic<bool>& stop,
               const std::function<void(const std::string& url)>& on_listening) {
  const SiteFiles page = [&html](const std::string& path) -> std::optional<ServedFile> {
    if (path == "/" || path == "/index.html") return ServedFile{html};
    return std::nullopt;
  };
  serveSite(page, port, stop, on_listening);
}

void serveSite(const SiteFiles& files, std::uint16_t port, const std::atomic<bool>& stop,
               const std::function<void(const std::string& url)>& on_listening) {
  Socket listener(::socket(AF_INET, SOCK_STREAM, 0));
  if (listener.fd < 0) throw common::InputError(fmt::format("view: cannot open a socket: {}", std::strerror(errno)));
  const int reuse = 1;
  ::setsockopt(listener.fd, SOL_SOCKET, SO_REUSEADDR, &reuse, sizeof(reuse));
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(port);
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::bind(listener.fd, reinterpret_cast<const sockaddr*>(&address), sizeof(address)) != 0 || ::listen(listener.fd, 16) != 0) {
    throw common::InputError(fmt::format("--port {}: cannot listen on 127.0.0.1:{}: {}", port, port, std::strerror(errno)));
  }
  socklen_t length = sizeof(address);
  ::getsockname(listener.fd, reinterpret_cast<sockaddr*>(&address), &length);
  on_listening(fmt::format("http://127.0.0.1:{}/", ntohs(address.sin_port)));
  while (!stop.load()) {
    pollfd ready{listener.fd, POLLIN, 0};
    if (::poll(&ready, 1, 100) <= 0) continue;
    Socket client(::accept(listener.fd, nullptr, nullptr));
    if (client.fd >= 0) answer(client.fd, files, stop);
  }
}

}  // namespace quadtrack::viewer
