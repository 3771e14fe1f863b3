#pragma once
// What the harnesses share: a per-process scratch folder for the parsers that read files
// (the same file names on every input, so nothing accumulates; removed at exit), and a
// chunk-size stream for the streaming parsers. Nothing here writes outside that folder.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <system_error>

namespace quadtrack::fuzz {

/// The process's scratch folder: $TMPDIR (or /tmp)/quadtrack-fuzz-PID, made on first use and
/// removed when the process exits normally (libFuzzer's end, -runs, a reproduction run).
inline const std::filesystem::path& scratchFolder() {
  // Never destroyed (reachable, so no leak): the exit handler below still reads it.
  static const std::filesystem::path* const folder = [] {
    auto* path = new std::filesystem::path(std::filesystem::temp_directory_path() /
                                           ("quadtrack-fuzz-" + std::to_string(::getpid())));
    std::filesystem::remove_all(*path);
    std::filesystem::create_directories(*path);
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(scratchFolder(), ec);
    });
    return path;
  }();
  return *folder;
}

/// Writes bytes to scratchFolder()/relative (its folders made as needed) and returns the path.
inline std::filesystem::path writeScratchFile(const std::filesystem::path& relative, std::string_view bytes) {
  const std::filesystem::path path = scratchFolder() / relative;
  std::filesystem::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) std::abort();  // the harness's own failure, not the parser's
  return path;
}

/// A rejected input's error, printed when QUADTRACK_FUZZ_VERBOSE is set (to see why a seed
/// or a reproduced input fails); silent otherwise.
inline void noteRejected(const std::exception& error) {
  static const bool verbose = std::getenv("QUADTRACK_FUZZ_VERBOSE") != nullptr;
  if (verbose) std::fprintf(stderr, "rejected: %s\n", error.what());
}

/// The input as text.
inline std::string_view asText(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

/// Chunk sizes for a streaming parser, from a 16-bit seed the input carries (xorshift):
/// 1 to 64 bytes each, so that frames split at every offset across the corpus.
class ChunkSizes {
 public:
  explicit ChunkSizes(std::uint16_t seed) : state_(seed | 0x10000u) {}
  std::size_t next() {
    state_ ^= state_ << 13;
    state_ ^= state_ >> 17;
    state_ ^= state_ << 5;
    return 1 + (state_ & 63u);
  }

 private:
  std::uint32_t state_;
};

}  // namespace quadtrack::fuzz
