#pragma once
// Runs a shell command from a test and captures what it prints: the command-line program
// (`runCli`) and other implementations' programs (python3-rosbag, node, rosbag play).

#include <string>

namespace quadtrack::test {

/// What a command did: its exit code (-1 when it did not exit normally, e.g. on a signal)
/// and what it printed on standard output.
struct CommandOutput {
  int exit_code = -1;
  std::string output;
};

/// Runs `command` with /bin/sh and returns its exit code and standard output (append
/// " 2>&1" to the command for its standard error too).
CommandOutput runCommand(const std::string& command);

/// The exit code of a child that pclose or waitpid reported as `status`: -1 unless it exited.
int exitCodeOf(int status);

#ifdef QUADTRACK_CLI
/// `quadtrack ARGUMENTS` of this build tree, with its standard error in the output.
inline CommandOutput runCli(const std::string& arguments) {
  // Appended piece by piece: GCC 12's -Warray-bounds misfires on the inlined concatenation.
  std::string command = QUADTRACK_CLI;
  command.append(" ").append(arguments).append(" 2>&1");
  return runCommand(command);
}
#endif

}  // namespace quadtrack::test
