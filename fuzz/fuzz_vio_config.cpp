// vio::parseVioConfig on a VIO configuration (`quadtrack vio --config`). Documented error:
// common::InputError.
#include <cstddef>
#include <cstdint>
#include <string>

#include "common/input_error.hpp"
#include "fuzz_support.hpp"
#include "vio/vio_config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    (void)quadtrack::vio::parseVioConfig(std::string(quadtrack::fuzz::asText(data, size)), "fuzz.yaml");
  } catch (const quadtrack::common::InputError& error) {
    quadtrack::fuzz::noteRejected(error);
  }
  return 0;
}
