#include "mavlink/crc.hpp"

namespace quadtrack::mavlink {

std::uint16_t crcAccumulate(const std::uint8_t* bytes, std::size_t size, std::uint16_t crc) {
  for (std::size_t i = 0; i < size; ++i) crc = crcAccumulate(bytes[i], crc);
  return crc;
}

std::uint16_t crcAccumulate(std::string_view text, std::uint16_t crc) {
  for (const char c : text) crc = crcAccumulate(static_cast<std::uint8_t>(c), crc);
  return crc;
}

}  // namespace quadtrack::mavlink
