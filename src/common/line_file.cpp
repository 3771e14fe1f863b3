#include "common/line_file.hpp"

#include <cerrno>
#include <filesystem>

#include <fmt/format.h>

#include "common/input_error.hpp"
#include "common/output_error.hpp"

namespace quadtrack::common {

LineFile::LineFile(const std::string& path, const std::string& header) : path_(path), out_(path, std::ios::binary) {
  errno = 0;
  if (!out_) throw InputError(fmt::format("{}: cannot open for writing: {}", path_, lastSystemError()));
  if (header.empty()) return;
  out_ << header << '\n' << std::flush;
  if (!out_) throw InputError(fmt::format("{}: cannot write: {}", path_, lastSystemError()));
  whole_bytes_ = header.size() + 1;
}

void LineFile::write(const std::string& text) {
  errno = 0;
  out_ << text << std::flush;
  if (out_) {
    whole_bytes_ += text.size();
    return;
  }
  const std::string reason = lastSystemError();
  // Cut the torn line off: a reader of the file (the replay page, a CSV reader) sees whole lines.
  out_.close();
  std::error_code ignored;
  std::filesystem::resize_file(path_, whole_bytes_, ignored);
  throw OutputError(path_, "cannot write: " + reason);
}

}  // namespace quadtrack::common
