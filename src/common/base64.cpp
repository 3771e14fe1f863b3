#include "common/base64.hpp"

namespace quadtrack::common {

std::string base64Encode(const std::uint8_t* bytes, std::size_t size) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((size + 2) / 3 * 4);
  for (std::size_t k = 0; k < size; k += 3) {
    const std::uint32_t b0 = bytes[k];
    const std::uint32_t b1 = k + 1 < size ? bytes[k + 1] : 0u;
    const std::uint32_t b2 = k + 2 < size ? bytes[k + 2] : 0u;
    const std::uint32_t triple = (b0 << 16) | (b1 << 8) | b2;
    out.push_back(kAlphabet[(triple >> 18) & 63]);
    out.push_back(kAlphabet[(triple >> 12) & 63]);
    out.push_back(k + 1 < size ? kAlphabet[(triple >> 6) & 63] : '=');
    out.push_back(k + 2 < size ? kAlphabet[triple & 63] : '=');
  }
  return out;
}

}  // namespace quadtrack::common
