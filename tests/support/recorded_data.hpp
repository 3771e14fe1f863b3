#pragma once
// Where the tests find the shared recorded data (../shared/data, see its README).

#include <cstdlib>
#include <filesystem>

namespace quadtrack::test {

/// $QUADTRACK_DATA_DIR, else ../shared/data next to the repository (QUADTRACK_SOURCE_DIR is
/// defined for every test target). Tests skip with a message when a folder is absent.
inline std::filesystem::path recordedDataFolder() {
  if (const char* folder = std::getenv("QUADTRACK_DATA_DIR")) return folder;
  return std::filesystem::path(QUADTRACK_SOURCE_DIR) / ".." / "shared" / "data";
}

}  // namespace quadtrack::test
