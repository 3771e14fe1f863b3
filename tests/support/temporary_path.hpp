#pragma once
// Paths for a test's files in the system's temporary folder, unique to the test process (the
// suites run in parallel under ctest, each test in a process of its own).

#include <unistd.h>

#include <filesystem>
#include <string>

namespace quadtrack::test {

/// temp_directory_path()/PREFIX_PID_NAME.
inline std::filesystem::path temporaryPath(const std::string& prefix, const std::string& name) {
  return std::filesystem::temp_directory_path() / (prefix + "_" + std::to_string(::getpid()) + "_" + name);
}

}  // namespace quadtrack::test
