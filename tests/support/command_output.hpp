#pragma once
// Runs a shell command from a test and captures what it prints, for the tests that check
// our files against other implementations' programs (python3-rosbag, node).

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <string>

namespace quadtrack::test {

/// What a command did: its exit code (-1 when it did not exit normally) and its stdout.
struct CommandOutput {
  int exit_code = -1;
  std::string output;
};

/// Runs `command` with /bin/sh and returns its exit code and standard output (append
/// " 2>&1" to the command for its standard error too).
inline CommandOutput runCommand(const std::string& command) {
  CommandOutput result;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return result;
  std::array<char, 65536> buffer{};
  std::size_t read = 0;
  while ((read = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) result.output.append(buffer.data(), read);
  const int status = pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

}  // namespace quadtrack::test
