#pragma once
// The exception for an output that cannot be written (a full disk, a file-size limit, a
// vanished folder), as opposed to bad input: the message names the file and the system's
// reason. The command line prints it and exits 3; `quadtrack run` first keeps what it wrote.

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>

namespace quadtrack::common {

/// An output file that could not be written; what() is "PATH: WHAT: REASON".
class OutputError : public std::runtime_error {
 public:
  OutputError(const std::string& path, const std::string& message)
      : std::runtime_error(path + ": " + message), path_(path) {}
  /// The file that could not be written.
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

/// The reason of the last failed system call (errno), e.g. "No space left on device";
/// "unknown reason" when errno is 0.
inline std::string lastSystemError() { return errno != 0 ? std::strerror(errno) : "unknown reason"; }

}  // namespace quadtrack::common
