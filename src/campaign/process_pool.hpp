#pragma once
// Child processes run side by side with a time limit each (POSIX): a campaign's runs are
// separate processes, so that one that crashes or hangs costs only itself. Each child gets
// its own process group, so that a time-out stops everything it started, and its output
// goes to a log file.

#include <atomic>
#include <functional>
#include <string>
#include <vector>

namespace quadtrack::campaign {

/// A command to run: argv[0] is the program's path (not searched in PATH).
struct ProcessJob {
  std::vector<std::string> argv;
  std::string log_path;  ///< stdout and stderr, truncated first
};

/// How a child ended.
struct ProcessOutcome {
  enum class Status {
    kExited,      ///< exit_code holds its status
    kSignalled,   ///< killed by a signal of its own (a crash): signal holds it
    kTimedOut,    ///< stopped at the time limit
    kNotStarted,  ///< the program could not be started (exit 127 from the child)
    kInterrupted, ///< stopped because the pool was asked to stop
  };
  Status status = Status::kNotStarted;
  int exit_code = -1;
  int signal = 0;
  double wall_s = 0.0;
};

/// "exited", "signalled", "timed_out", "not_started", "interrupted".
const char* toString(ProcessOutcome::Status status);

/// Runs jobs at most `parallel` at a time, in order, each stopped after time_limit_s
/// (SIGTERM to its group, SIGKILL 5 s later). on_done is called, in the caller's thread,
/// as each job ends, with its index. When *stop becomes true no further job starts and the
/// running ones are stopped (reported kInterrupted). Throws std::invalid_argument for
/// parallel < 1 or a non-positive time limit.
void runProcesses(const std::vector<ProcessJob>& jobs, int parallel, double time_limit_s,
                  const std::function<void(std::size_t, const ProcessOutcome&)>& on_done,
                  const std::atomic<bool>* stop = nullptr);

}  // namespace quadtrack::campaign
