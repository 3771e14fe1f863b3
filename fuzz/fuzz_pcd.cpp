// map::parsePcd on PCD bytes (ascii, binary and binary_compressed). Documented error:
// common::InputError.
#include <cstddef>
#include <cstdint>

#include "common/input_error.hpp"
#include "fuzz_support.hpp"
#include "map/pcd_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    (void)quadtrack::map::parsePcd(quadtrack::fuzz::asText(data, size), "fuzz.pcd");
  } catch (const quadtrack::common::InputError& error) {
    quadtrack::fuzz::noteRejected(error);
  }
  return 0;
}
