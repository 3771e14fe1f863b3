// A main for the harnesses outside libFuzzer: `fuzz_replay NAME FILE_OR_FOLDER...` runs harness
// NAME's LLVMFuzzerTestOneInput once on every file given, or in a folder given (in name
// order), as `fuzz_NAME FILE...` does under libFuzzer. It lets a tree without clang (the GCC
// ASan tree of `make test`) replay each harness's corpus, its seeds and regression inputs,
// under the sanitizers. A crash, an abort or a sanitizer report ends the process with a
// failure; an unknown harness, no input or an unreadable path is exit 2.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "replay_harnesses.hpp"

namespace {

using quadtrack::fuzz::ReplayHarness;

// The files of a path: itself, or a folder's regular files sorted by name.
std::vector<std::filesystem::path> inputsOf(const std::filesystem::path& path) {
  if (!std::filesystem::is_directory(path)) return {path};
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(path)) {
    if (entry.is_regular_file()) files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

const ReplayHarness* harnessNamed(const char* name) {
  for (const ReplayHarness& harness : quadtrack::fuzz::replayHarnesses()) {
    if (std::strcmp(harness.name, name) == 0) return &harness;
  }
  return nullptr;
}

std::string harnessNames() {
  std::string names;
  for (const ReplayHarness& harness : quadtrack::fuzz::replayHarnesses()) names += std::string(" ") + harness.name;
  return names;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s HARNESS FILE_OR_FOLDER... (harnesses:%s)\n", argv[0], harnessNames().c_str());
    return 2;
  }
  const ReplayHarness* harness = harnessNamed(argv[1]);
  if (harness == nullptr) {
    std::fprintf(stderr, "%s: no harness '%s' (expected one of:%s)\n", argv[0], argv[1], harnessNames().c_str());
    return 2;
  }
  if (harness->initialize != nullptr) harness->initialize(&argc, &argv);
  std::size_t replayed = 0;
  for (int k = 2; k < argc; ++k) {
    for (const std::filesystem::path& file : inputsOf(argv[k])) {
      std::ifstream in(file, std::ios::binary);
      if (!in) {
        std::fprintf(stderr, "%s: cannot read %s\n", argv[0], file.c_str());
        return 2;
      }
      const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      harness->test_one_input(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
      ++replayed;
    }
  }
  std::printf("%s: %zu inputs replayed\n", harness->name, replayed);
  return replayed > 0 ? 0 : 2;
}
