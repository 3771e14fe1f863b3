#pragma once
// Base64 (RFC 4648, standard alphabet, '=' padding): binary data inside JSON and data: URLs
// (run.mcap's images, the replay page's camera images).

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace quadtrack::common {

/// `bytes` in base64, padded to a multiple of 4 characters.
std::string base64Encode(const std::uint8_t* bytes, std::size_t size);

/// `bytes` in base64, padded to a multiple of 4 characters.
inline std::string base64Encode(const std::vector<std::uint8_t>& bytes) { return base64Encode(bytes.data(), bytes.size()); }

}  // namespace quadtrack::common
