// scenario::loadFaultsFile on a `run --faults` file (a `faults:` section and nothing else),
// through a scratch file. Documented error: common::InputError.
#include <cstddef>
#include <cstdint>

#include "common/input_error.hpp"
#include "fuzz_support.hpp"
#include "scenario/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = quadtrack::fuzz::writeScratchFile("faults.yaml", quadtrack::fuzz::asText(data, size));
  try {
    (void)quadtrack::scenario::loadFaultsFile(path.string()).any();
  } catch (const quadtrack::common::InputError& error) {
    quadtrack::fuzz::noteRejected(error);
  }
  return 0;
}
