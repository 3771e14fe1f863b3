#include "apps/stop_on_signal.hpp"

#include <csignal>

namespace quadtrack::apps {
namespace {

// Set by SIGINT/SIGTERM; a signal handler can only reach a flag of static storage, so this
// is the one global of the command line, read by the commands once per step.
std::atomic<bool> g_stop_requested{false};

extern "C" void requestStop(int /*signal*/) { g_stop_requested.store(true); }

}  // namespace

StopOnSignal::StopOnSignal() : previous_int_(std::signal(SIGINT, requestStop)), previous_term_(std::signal(SIGTERM, requestStop)) {
  g_stop_requested.store(false);
}

StopOnSignal::~StopOnSignal() {
  std::signal(SIGINT, previous_int_);
  std::signal(SIGTERM, previous_term_);
}

const std::atomic<bool>* StopOnSignal::flag() const { return &g_stop_requested; }

}  // namespace quadtrack::apps
