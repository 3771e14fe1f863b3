#pragma once
// A real ROS 1 master for a test, and the ROS programs a test runs against it (rosbag's play
// and record), each in its own process group and stopped at the end, leaving no process.
// Header-only, C++20, no ROS headers: the master is Debian's `rosmaster --core` (ros-core),
// its readiness asked over XML-RPC (getSystemState) by /usr/bin/python3's xmlrpc.client.
//
// RosMaster picks a free port and a fresh ROS_HOME (logs, rospack's cache) and gives the
// environment (ROS_MASTER_URI, ROS_HOME, ROS_LOG_DIR, ROS_IP) to every process it starts;
// exportToThisProcess() also sets it in the test's own process, before roscpp is initialised
// in it (roscpp reads ROS_MASTER_URI once, at ros::init).
//
// Stopping: rosmaster ignores SIGINT when started in the background (its Python handler is
// not installed over an inherited SIG_IGN), so it gets SIGTERM; play and record get SIGINT,
// on which record closes its bag. The programs are started with SIGINT and SIGTERM at their
// defaults and an empty signal mask whatever the test process has. Run /usr/lib/rosbag/play
// and /usr/lib/rosbag/record, not the /usr/bin/rosbag wrapper, which a signal cannot stop
// cleanly (it leaves record's bag as .active).

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <system_error>
#include <thread>
#include <utility>
#include <vector>

#include "support/command_output.hpp"

extern char** environ;

namespace quadtrack::test {

inline const std::string kRosPython = "/usr/bin/python3";  // has the ROS modules; xmlrpc.client is stdlib
inline const std::string kRosbagPlay = "/usr/lib/rosbag/play";
inline const std::string kRosbagRecord = "/usr/lib/rosbag/record";

/// A TCP port free on 127.0.0.1 at the time of the call (the kernel's pick).
inline int freeTcpPort() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) throw std::system_error(errno, std::generic_category(), "socket");
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  address.sin_port = 0;
  socklen_t length = sizeof(address);
  if (::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length) != 0) {
    const int error = errno;
    ::close(fd);
    throw std::system_error(error, std::generic_category(), "bind 127.0.0.1:0");
  }
  ::close(fd);
  return ntohs(address.sin_port);
}

/// Single-quotes `text` for /bin/sh.
inline std::string shellQuoted(const std::string& text) {
  std::string quoted = "'";
  for (const char c : text) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return quoted + "'";
}

/// `/usr/bin/python3 -c SCRIPT ARGUMENTS...` for /bin/sh, every word quoted.
inline std::string pythonCommand(const std::string& script, const std::vector<std::string>& arguments) {
  std::string command = kRosPython;
  command += " -c ";
  command += shellQuoted(script);
  for (const std::string& argument : arguments) {
    command += ' ';
    command += shellQuoted(argument);
  }
  return command;
}

/// A child process leading its own process group. Stopped (the whole group) when destroyed.
class RosProcess {
 public:
  RosProcess() = default;
  RosProcess(pid_t pid, std::string name) : pid_(pid), name_(std::move(name)) {}
  RosProcess(RosProcess&& other) noexcept { *this = std::move(other); }
  RosProcess& operator=(RosProcess&& other) noexcept {
    if (this != &other) {
      stop();
      pid_ = std::exchange(other.pid_, -1);
      name_ = std::move(other.name_);
      status_ = std::exchange(other.status_, std::nullopt);
    }
    return *this;
  }
  RosProcess(const RosProcess&) = delete;
  RosProcess& operator=(const RosProcess&) = delete;
  ~RosProcess() { stop(); }

  pid_t pid() const { return pid_; }
  const std::string& name() const { return name_; }

  /// Whether the process has not exited yet.
  bool running() {
    if (pid_ < 0 || status_) return false;
    siginfo_t info{};
    if (::waitid(P_PID, static_cast<id_t>(pid_), &info, WEXITED | WNOHANG | WNOWAIT) != 0) return false;
    return info.si_pid == 0;
  }

  /// Waits up to `timeout_s` for the process to exit; its exit code (-1 when a signal ended
  /// it), or nothing when it still runs. What is left of its group is killed once it exited.
  std::optional<int> wait(double timeout_s) {
    if (status_ || pid_ < 0) return status_;
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (running()) {
      if (std::chrono::steady_clock::now() >= end) return std::nullopt;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    reap();
    return status_;
  }

  /// Sends `signal` to the group, waits up to `grace_s`, then SIGKILLs the group; the exit
  /// code (-1 when a signal ended it). Nothing is left of the group afterwards.
  int stop(int signal = SIGINT, double grace_s = 10.0) {
    if (pid_ < 0) return -1;
    if (!status_) {
      if (running()) ::kill(-pid_, signal);
      if (!wait(grace_s)) {
        ::kill(-pid_, SIGKILL);
        wait(5.0);
      }
    }
    const int code = status_.value_or(-1);
    pid_ = -1;
    return code;
  }

 private:
  // The child has exited (a zombie keeps its group id reserved): kill what remains of its
  // group, then collect it.
  void reap() {
    ::kill(-pid_, SIGKILL);
    int status = 0;
    while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
    status_ = exitCodeOf(status);
  }

  pid_t pid_ = -1;
  std::string name_;
  std::optional<int> status_;
};

/// `rosmaster --core` on a free port with its own ROS_HOME, ready when constructed, stopped
/// (SIGTERM to its group, SIGKILL after 5 s) and its ROS_HOME removed when destroyed. Destroy
/// the RosProcesses it started and shut roscpp down in this process before it.
class RosMaster {
 public:
  explicit RosMaster(double ready_timeout_s = 30.0) {
    std::string pattern = (std::filesystem::temp_directory_path() / "quadtrack_ros_XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) throw std::system_error(errno, std::generic_category(), "mkdtemp");
    home_ = pattern;
    std::filesystem::create_directories(home_ / "log");
    port_ = freeTcpPort();
    uri_ = "http://127.0.0.1:" + std::to_string(port_);
    master_ = spawn({"/usr/bin/rosmaster", "--core", "-p", std::to_string(port_)}, "rosmaster");
    const CommandOutput ready = runWithEnvironment(pythonCommand(R"(
import sys, time, xmlrpc.client
end = time.time() + float(sys.argv[2])
while time.time() < end:
    try:
        if xmlrpc.client.ServerProxy(sys.argv[1]).getSystemState('/quadtrack_test')[0] == 1:
            sys.exit(0)
    except OSError:
        pass
    time.sleep(0.02)
sys.exit(1)
)",
                                                                 {uri_, std::to_string(ready_timeout_s)}) +
                                                   " 2>&1");
    if (ready.exit_code != 0) {
      master_.stop(SIGTERM, 5.0);
      std::error_code ignored;
      std::filesystem::remove_all(home_, ignored);
      throw std::runtime_error("rosmaster on port " + std::to_string(port_) + " not ready after " +
                               std::to_string(ready_timeout_s) + " s: " + ready.output);
    }
  }
  ~RosMaster() {
    master_.stop(SIGTERM, 5.0);
    std::error_code ignored;
    std::filesystem::remove_all(home_, ignored);
  }
  RosMaster(const RosMaster&) = delete;
  RosMaster& operator=(const RosMaster&) = delete;

  int port() const { return port_; }
  const std::string& uri() const { return uri_; }
  const std::filesystem::path& home() const { return home_; }
  bool running() { return master_.running(); }

  /// The ROS environment of the processes this master's tests start.
  std::vector<std::pair<std::string, std::string>> environment() const {
    return {{"ROS_MASTER_URI", uri_},
            {"ROS_HOME", home_.string()},
            {"ROS_LOG_DIR", (home_ / "log").string()},
            {"ROS_IP", "127.0.0.1"}};
  }

  /// Sets environment() in this process (a test's, before ros::init).
  void exportToThisProcess() const {
    for (const auto& [name, value] : environment()) ::setenv(name.c_str(), value.c_str(), 1);
    ::unsetenv("ROS_HOSTNAME");
  }

  /// Starts `argv` (argv[0] a path) with environment() in its own process group, stdin from
  /// /dev/null, stdout and stderr into home()/NAME.log (its `log_name`). The program gets
  /// SIGTERM when this process dies (prctl's PR_SET_PDEATHSIG, set by a python3 that then
  /// execs it), so that a test that crashes leaves no master or recorder behind.
  RosProcess spawn(const std::vector<std::string>& program, const std::string& log_name) const {
    std::vector<std::string> argv = {kRosPython, "-c",
                                     "import ctypes, os, signal, sys\n"
                                     "ctypes.CDLL(None).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG\n"
                                     "if os.getppid() != int(sys.argv[1]): sys.exit(1)\n"
                                     "os.execv(sys.argv[2], sys.argv[2:])\n",
                                     std::to_string(::getpid())};
    argv.insert(argv.end(), program.begin(), program.end());
    std::vector<std::string> env_strings;
    const auto overridden = [&](const char* entry) {
      for (const auto& [name, value] : environment()) {
        if (std::strncmp(entry, name.c_str(), name.size()) == 0 && entry[name.size()] == '=') return true;
      }
      return std::strncmp(entry, "ROS_HOSTNAME=", 13) == 0;
    };
    for (char** e = environ; *e != nullptr; ++e) {
      if (!overridden(*e)) env_strings.emplace_back(*e);
    }
    for (const auto& [name, value] : environment()) env_strings.push_back(name + "=" + value);
    std::vector<char*> envp;
    for (std::string& s : env_strings) envp.push_back(s.data());
    envp.push_back(nullptr);
    std::vector<std::string> args = argv;
    std::vector<char*> argvp;
    for (std::string& s : args) argvp.push_back(s.data());
    argvp.push_back(nullptr);

    const std::string log = (home_ / (log_name + ".log")).string();
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
    posix_spawnattr_t attributes;
    posix_spawnattr_init(&attributes);
    posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGDEF | POSIX_SPAWN_SETSIGMASK);
    posix_spawnattr_setpgroup(&attributes, 0);
    sigset_t defaults;
    sigemptyset(&defaults);
    sigaddset(&defaults, SIGINT);
    sigaddset(&defaults, SIGTERM);
    sigaddset(&defaults, SIGPIPE);
    posix_spawnattr_setsigdefault(&attributes, &defaults);
    sigset_t empty;
    sigemptyset(&empty);
    posix_spawnattr_setsigmask(&attributes, &empty);
    pid_t pid = -1;
    const int error = ::posix_spawn(&pid, argvp[0], &actions, &attributes, argvp.data(), envp.data());
    posix_spawn_file_actions_destroy(&actions);
    posix_spawnattr_destroy(&attributes);
    if (error != 0) throw std::system_error(error, std::generic_category(), "posix_spawn " + program.front());
    return RosProcess(pid, log_name);
  }

  /// /usr/lib/rosbag/play -q BAG OPTIONS... [--topics TOPICS...]. With --wait-for-subscribers
  /// in `options` and the topics named (a bag's topic nobody subscribes would make it wait for
  /// ever), it starts once each topic has a subscriber connected.
  RosProcess play(const std::string& bag, const std::vector<std::string>& options = {},
                  const std::vector<std::string>& topics = {}, const std::string& log_name = "play") const {
    std::vector<std::string> argv = {kRosbagPlay, "-q", bag};
    argv.insert(argv.end(), options.begin(), options.end());
    if (!topics.empty()) {
      argv.emplace_back("--topics");
      argv.insert(argv.end(), topics.begin(), topics.end());
    }
    return spawn(argv, log_name);
  }

  /// /usr/lib/rosbag/record -O OUT_BAG TOPICS... __name:=NODE_NAME; stop it with SIGINT
  /// (RosProcess::stop()) for a complete bag. Wait for it with waitForSubscriber (all topics).
  RosProcess record(const std::string& out_bag, const std::vector<std::string>& topics,
                    const std::string& node_name = "quadtrack_test_record") const {
    std::vector<std::string> argv = {kRosbagRecord, "-O", out_bag};
    argv.insert(argv.end(), topics.begin(), topics.end());
    argv.push_back("__name:=" + node_name);
    return spawn(argv, node_name);
  }

  /// Waits until the master lists `node` (e.g. "/quadtrack_test_record") among the
  /// subscribers of every topic of `topics`. The master knows a subscription before its
  /// connection to a publisher is up: check the publisher's side too when it matters.
  bool waitForSubscriber(const std::vector<std::string>& topics, const std::string& node, double timeout_s) const {
    std::string script = R"(
import sys, time, xmlrpc.client
uri, node, timeout, topics = sys.argv[1], sys.argv[2], float(sys.argv[3]), sys.argv[4:]
end = time.time() + timeout
while time.time() < end:
    try:
        subscribers = dict(xmlrpc.client.ServerProxy(uri).getSystemState('/quadtrack_test')[2][1])
        if all(node in subscribers.get(t, []) for t in topics):
            sys.exit(0)
    except OSError:
        pass
    time.sleep(0.05)
sys.exit(1)
)";
    std::vector<std::string> arguments = {uri_, node, std::to_string(timeout_s)};
    arguments.insert(arguments.end(), topics.begin(), topics.end());
    std::string command = pythonCommand(script, arguments);
    command += " 2>&1";
    return runWithEnvironment(command).exit_code == 0;
  }

  /// Runs a shell command with environment() (e.g. "/usr/bin/rosparam set /a 1").
  CommandOutput runWithEnvironment(const std::string& command) const {
    std::string line = "env -u ROS_HOSTNAME";
    for (const auto& [name, value] : environment()) {
      line += ' ';
      line += name;
      line += '=';
      line += shellQuoted(value);
    }
    line += ' ';
    line += command;
    return runCommand(line);
  }

 private:
  std::filesystem::path home_;
  int port_ = 0;
  std::string uri_;
  RosProcess master_;
};

}  // namespace quadtrack::test
