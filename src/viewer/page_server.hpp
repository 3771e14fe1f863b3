#pragma once
// `quadtrack view`'s server: a run's page, or a campaign's index and its runs' pages, over
// HTTP on 127.0.0.1, until told to stop.

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>

namespace quadtrack::viewer {

/// What the server answers for a path: a body and its content type; nullopt means 404.
struct ServedFile {
  std::string body;
  std::string content_type = "text/html; charset=utf-8";
};
/// The files of a site by request path ("/", "/runs/ID/", ...); an exception it throws
/// (common::InputError for a run the page cannot show) the server answers with 500 and the
/// exception's message.
using SiteFiles = std::function<std::optional<ServedFile>(const std::string& path)>;

/// Serves `files` on 127.0.0.1:`port` (0: a free port), one client at a time (2 s to send
/// its request, 30 s to take the answer), calls `on_listening` with the URL once it accepts
/// connections, and returns when `stop` becomes true (checked every 100 ms, also while
/// sending). Throws common::InputError when it cannot listen.
void serveSite(const SiteFiles& files, std::uint16_t port, const std::atomic<bool>& stop,
               const std::function<void(const std::string& url)>& on_listening);

/// serveSite with one page, `html`, at / (and /index.html); 404 for anything else.
void servePage(const std::string& html, std::uint16_t port, const std::atomic<bool>& stop,
               const std::function<void(const std::string& url)>& on_listening);

}  // namespace quadtrack::viewer
