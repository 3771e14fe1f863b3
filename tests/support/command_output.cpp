#include "support/command_output.hpp"

#include <sys/wait.h>

#include <array>
#include <cstdio>

namespace quadtrack::test {

int exitCodeOf(int status) { return status != -1 && WIFEXITED(status) ? WEXITSTATUS(status) : -1; }

CommandOutput runCommand(const std::string& command) {
  CommandOutput result;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return result;
  std::array<char, 65536> buffer{};
  std::size_t read = 0;
  while ((read = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) result.output.append(buffer.data(), read);
  result.exit_code = exitCodeOf(pclose(pipe));
  return result;
}

}  // namespace quadtrack::test
