#pragma once
// The checksum of MAVLink frames: CRC-16/MCRF4XX (the X.25 polynomial 0x1021, reflected,
// initial value 0xFFFF, no final XOR), accumulated byte by byte as the MAVLink serialization
// specification gives it (https://mavlink.io/en/guide/serialization.html#checksum).

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace quadtrack::mavlink {

/// The CRC's initial value.
inline constexpr std::uint16_t kCrcInitial = 0xFFFF;

/// The CRC after one more byte.
constexpr std::uint16_t crcAccumulate(std::uint8_t byte, std::uint16_t crc) {
  std::uint8_t tmp = static_cast<std::uint8_t>(byte ^ static_cast<std::uint8_t>(crc & 0xFF));
  tmp = static_cast<std::uint8_t>(tmp ^ static_cast<std::uint8_t>(tmp << 4));
  return static_cast<std::uint16_t>((crc >> 8) ^ (static_cast<std::uint16_t>(tmp) << 8) ^ (static_cast<std::uint16_t>(tmp) << 3) ^
                                    (tmp >> 4));
}

/// The CRC of `size` bytes, continued from `crc`.
std::uint16_t crcAccumulate(const std::uint8_t* bytes, std::size_t size, std::uint16_t crc = kCrcInitial);

/// The CRC of a string's characters (for CRC_EXTRA), continued from `crc`.
std::uint16_t crcAccumulate(std::string_view text, std::uint16_t crc = kCrcInitial);

}  // namespace quadtrack::mavlink
