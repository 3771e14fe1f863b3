#pragma once
// `quadtrack view`'s server: one page over HTTP on 127.0.0.1, until told to stop.

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>

namespace quadtrack::viewer {

/// Serves `html` at / (and 404 for anything else) on 127.0.0.1:`port` (0: a free port), one
/// client at a time (2 s to send its request, 30 s to take the page), calls `on_listening`
/// with the URL once it accepts connections, and returns when `stop` becomes true (checked
/// every 100 ms, also while sending). Throws common::InputError when it cannot listen.
void servePage(const std::string& html, std::uint16_t port, const std::atomic<bool>& stop,
               const std::function<void(const std::string& url)>& on_listening);

}  // namespace quadtrack::viewer
