#include "apps/stop_on_signal.hpp"

#include <csignal>

namespace quadtrack::apps {
namespace {

// Set by SIGINT/SIGTERM; a signal handler can only reach a flag of static storage, so this
// is the one global of the command line, read by the commands once per step.
std::atomic<bool> g_stop_requested{false};

extern "C" void requestStop(int /*signal*/) { g_stop_requested.store(true); }

// The flag is cleared before the handlers go in, so that no signal in between is lost.
bool clearedFirst() {
  g_stop_requested.store(false);
  return true;
}

}  // namespace

StopOnSignal::StopOnSignal()
    : previous_int_((clearedFirst(), std::signal(SIGINT, requestStop))), previous_term_(std::signal(SIGTERM, requestStop)) {}

StopOnSignal::~StopOnSignal() {
  std::signal(SIGINT, previous_int_);
  std::signal(SIGTERM, previous_term_);
}

const std::atomic<bool>* StopOnSignal::flag() const { return &g_stop_requested; }

}  // namespace quadtrack::apps
