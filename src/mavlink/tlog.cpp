#include "mavlink/tlog.hpp"

#include <chrono>
#include <iterator>

#include <fmt/format.h>

#include "common/input_error.hpp"
#include "mavlink/frame.hpp"

namespace quadtrack::mavlink {

std::unique_ptr<TlogWriter> TlogWriter::open(const std::string& path, std::string* error) {
  std::ofstream stream(path, std::ios::binary | std::ios::trunc);
  if (!stream) {
    *error = path + ": cannot create the telemetry log";
    return nullptr;
  }
  return std::unique_ptr<TlogWriter>(new TlogWriter(path, std::move(stream)));
}

bool TlogWriter::write(std::uint64_t time_us, std::span<const std::uint8_t> frame) {
  char stamp[8];
  for (int k = 0; k < 8; ++k) stamp[k] = static_cast<char>((time_us >> (56 - 8 * k)) & 0xFF);
  stream_.write(stamp, sizeof(stamp));
  stream_.write(reinterpret_cast<const char*>(frame.data()), static_cast<std::streamsize>(frame.size()));
  stream_.flush();
  return static_cast<bool>(stream_);
}

std::vector<TlogRecord> readTlog(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw common::InputError(path + ": cannot open the telemetry log");
  const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<TlogRecord> records;
  std::size_t offset = 0;
  while (offset < bytes.size()) {
    if (bytes.size() - offset < 8 + kHeaderLength) {
      throw common::InputError(fmt::format("{}: the record at byte {} is cut off", path, offset));
    }
    TlogRecord record;
    for (int k = 0; k < 8; ++k) record.time_us = (record.time_us << 8) | bytes[offset + static_cast<std::size_t>(k)];
    const std::size_t start = offset + 8;
    if (bytes[start] != kMagicV2) {
      throw common::InputError(fmt::format("{}: the record at byte {} holds no MAVLink 2 frame", path, offset));
    }
    const bool is_signed = (bytes[start + 2] & kIncompatSigned) != 0;
    const std::size_t length = kHeaderLength + bytes[start + 1] + kChecksumLength + (is_signed ? kSignatureLength : 0);
    if (bytes.size() - start < length) throw common::InputError(fmt::format("{}: the record at byte {} is cut off", path, offset));
    record.frame.assign(bytes.begin() + static_cast<std::ptrdiff_t>(start), bytes.begin() + static_cast<std::ptrdiff_t>(start + length));
    records.push_back(std::move(record));
    offset = start + length;
  }
  return records;
}

std::uint64_t unixTimeMicroseconds() {
  return static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch()).count());
}

}  // namespace quadtrack::mavlink
