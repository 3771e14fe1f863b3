#pragma once
// Ctrl-C (SIGINT) and SIGTERM as a request to stop: the long-running commands (run, sitl)
// poll the flag once per step and then finish their output.

#include <atomic>

namespace quadtrack::apps {

/// Installs the handlers for its lifetime (restoring the previous ones after) and clears
/// the request when made.
class StopOnSignal {
 public:
  StopOnSignal();
  ~StopOnSignal();
  StopOnSignal(const StopOnSignal&) = delete;
  StopOnSignal& operator=(const StopOnSignal&) = delete;

  /// The flag the handlers set.
  const std::atomic<bool>* flag() const;
  bool requested() const { return flag()->load(); }

 private:
  void (*previous_int_)(int);
  void (*previous_term_)(int);
};

}  // namespace quadtrack::apps
