#pragma once
// Telemetry logs as QGroundControl and MAVProxy write them (.tlog): every MAVLink frame
// prefixed by the time it was sent or received, in µs since the UNIX epoch, as an 8-byte
// big-endian integer, with nothing else in the file, so that any MAVLink tool replays it.

#include <cstdint>
#include <fstream>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace quadtrack::mavlink {

/// Appends frames to a .tlog; each write is flushed so that a crash loses nothing written.
class TlogWriter {
 public:
  /// Creates (truncates) the file; nullptr with *error naming it when it cannot.
  static std::unique_ptr<TlogWriter> open(const std::string& path, std::string* error);

  /// One frame at time_us; false (and the writer stays failed) when the disk refused it.
  bool write(std::uint64_t time_us, std::span<const std::uint8_t> frame);
  const std::string& path() const { return path_; }

 private:
  TlogWriter(std::string path, std::ofstream stream) : path_(std::move(path)), stream_(std::move(stream)) {}

  std::string path_;
  std::ofstream stream_;
};

/// One time-stamped record of a .tlog: its time and the frame's bytes.
struct TlogRecord {
  std::uint64_t time_us = 0;
  std::vector<std::uint8_t> frame;
};

/// The records of a .tlog whose frames are MAVLink 2 (their lengths read from their
/// headers); throws common::InputError naming the file and the byte offset of a record
/// that is cut off or does not start with a MAVLink 2 frame.
std::vector<TlogRecord> readTlog(const std::string& path);

/// Microseconds since the UNIX epoch, now (the .tlog time base).
std::uint64_t unixTimeMicroseconds();

}  // namespace quadtrack::mavlink
