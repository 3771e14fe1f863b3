#pragma once
// A text file written line by line, each line flushed, so that a reader (or a run that was
// killed) has every line written so far. A line that cannot be written (a full disk, a
// file-size limit) is taken back: the file is cut to its last whole line, and
// common::OutputError names the file and the reason.

#include <cstdint>
#include <fstream>
#include <string>

namespace quadtrack::common {

/// One output file of whole lines.
class LineFile {
 public:
  LineFile() = default;
  /// Creates (truncates) the file, writing `header` as its first line unless empty. Throws
  /// InputError naming the file when it cannot be created (before a run starts, bad --out).
  LineFile(const std::string& path, const std::string& header);

  /// Appends `text` (one or more whole lines, each ending in '\n') and flushes it; throws
  /// OutputError, the file cut back to what it held before, when it cannot.
  void write(const std::string& text);

  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::ofstream out_;
  std::uintmax_t whole_bytes_ = 0;  ///< the file's size after its last whole line
};

}  // namespace quadtrack::common
