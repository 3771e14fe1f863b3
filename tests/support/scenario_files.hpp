#pragma once
// The repository's scenario files, read as text for tests that parse variants of them.

#include <filesystem>
#include <string>

#include "common/file_io.hpp"

namespace quadtrack::test {

/// The text of scenarios/<name>.yaml (QUADTRACK_SOURCE_DIR is defined for every test target).
inline std::string scenarioFileText(const std::string& name) {
  // A path, not string concatenation: GCC 12 warns falsely (-Warray-bounds) on the latter
  // once this is inlined.
  const std::filesystem::path file = std::filesystem::path(QUADTRACK_SOURCE_DIR) / "scenarios" / (name + ".yaml");
  return common::readFile(file.string(), 1 << 20);
}

/// The text of the built-in scenario the system suites vary.
inline std::string paperObstaclesText() { return scenarioFileText("paper_obstacles"); }

}  // namespace quadtrack::test
