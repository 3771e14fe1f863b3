#include "campaign/process_pool.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <chrono>
#include <cmath>
#include <optional>
#include <stdexcept>
#include <thread>

extern char** environ;

namespace quadtrack::campaign {

namespace {

using Clock = std::chrono::steady_clock;

constexpr double kKillGraceS = 5.0;  // between SIGTERM (the run writes its output) and SIGKILL

struct Running {
  std::size_t job = 0;
  pid_t pid = 0;
  Clock::time_point start;
  std::optional<Clock::time_point> terminated;  // when SIGTERM was sent
  ProcessOutcome::Status stop_reason = ProcessOutcome::Status::kExited;
};

double secondsSince(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

// Starts the job in a process group of its own, stdin from /dev/null, stdout and stderr
// to its log; the signals this process may ignore are reset to their defaults.
std::optional<pid_t> spawn(const ProcessJob& job) {
  posix_spawn_file_actions_t files;
  posix_spawn_file_actions_init(&files);
  posix_spawn_file_actions_addopen(&files, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&files, 1, job.log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&files, 1, 2);
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  sigset_t defaults;
  sigemptyset(&defaults);
  sigaddset(&defaults, SIGINT);
  sigaddset(&defaults, SIGTERM);
  sigaddset(&defaults, SIGPIPE);
  posix_spawnattr_setsigdefault(&attributes, &defaults);
  posix_spawnattr_setpgroup(&attributes, 0);
  posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGDEF);
  std::vector<char*> argv;
  for (const std::string& arg : job.argv) argv.push_back(const_cast<char*>(arg.c_str()));
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int error = posix_spawn(&pid, argv[0], &files, &attributes, argv.data(), environ);
  posix_spawnattr_destroy(&attributes);
  posix_spawn_file_actions_destroy(&files);
  if (error != 0) return std::nullopt;
  return pid;
}

ProcessOutcome outcomeOf(const Running& run, int status) {
  ProcessOutcome outcome;
  outcome.wall_s = secondsSince(run.start);
  if (run.stop_reason != ProcessOutcome::Status::kExited) {
    outcome.status = run.stop_reason;
  } else if (WIFEXITED(status)) {
    outcome.status = ProcessOutcome::Status::kExited;
  } else {
    outcome.status = ProcessOutcome::Status::kSignalled;
  }
  if (WIFEXITED(status)) outcome.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) outcome.signal = WTERMSIG(status);
  return outcome;
}

// Asks a child's group to stop, then forces it after the grace time.
void stopGroup(Running& run, ProcessOutcome::Status reason) {
  if (!run.terminated) {
    run.stop_reason = reason;
    run.terminated = Clock::now();
    kill(-run.pid, SIGTERM);
    return;
  }
  if (secondsSince(*run.terminated) > kKillGraceS) kill(-run.pid, SIGKILL);
}

}  // namespace

const char* toString(ProcessOutcome::Status status) {
  switch (status) {
    case ProcessOutcome::Status::kExited: return "exited";
    case ProcessOutcome::Status::kSignalled: return "signalled";
    case ProcessOutcome::Status::kTimedOut: return "timed_out";
    case ProcessOutcome::Status::kNotStarted: return "not_started";
    case ProcessOutcome::Status::kInterrupted: return "interrupted";
  }
  return "unknown";
}

void runProcesses(const std::vector<ProcessJob>& jobs, int parallel, double time_limit_s,
                  const std::function<void(std::size_t, const ProcessOutcome&)>& on_done,
                  const std::atomic<bool>* stop) {
  if (parallel < 1) throw std::invalid_argument("runProcesses: parallel must be >= 1");
  if (!(time_limit_s > 0.0) || !std::isfinite(time_limit_s)) {
    throw std::invalid_argument("runProcesses: time limit must be finite and > 0");
  }
  std::vector<Running> running;
  std::size_t next = 0;
  const auto stopping = [&] { return stop != nullptr && stop->load(); };
  while (next < jobs.size() || !running.empty()) {
    while (!stopping() && next < jobs.size() && static_cast<int>(running.size()) < parallel) {
      const std::size_t job = next++;
      const std::optional<pid_t> pid = spawn(jobs[job]);
      if (!pid) {
        on_done(job, ProcessOutcome{});
        continue;
      }
      running.push_back({job, *pid, Clock::now(), std::nullopt, ProcessOutcome::Status::kExited});
    }
    if (stopping()) next = jobs.size();
    for (std::size_t i = 0; i < running.size();) {
      Running& run = running[i];
      int status = 0;
      if (waitpid(run.pid, &status, WNOHANG) == run.pid) {
        const ProcessOutcome outcome = outcomeOf(run, status);
        const std::size_t job = run.job;
        running.erase(running.begin() + static_cast<std::ptrdiff_t>(i));
        on_done(job, outcome);
        continue;
      }
      if (stopping()) {
        stopGroup(run, ProcessOutcome::Status::kInterrupted);
      } else if (run.terminated || secondsSince(run.start) > time_limit_s) {
        stopGroup(run, ProcessOutcome::Status::kTimedOut);
      }
      ++i;
    }
    if (!running.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

}  // namespace quadtrack::campaign
