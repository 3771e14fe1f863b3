// scenario::parseScenario on scenario YAML (the `faults:` section included). Documented
// error: common::InputError.
#include <cstddef>
#include <cstdint>
#include <string>

#include "common/input_error.hpp"
#include "fuzz_support.hpp"
#include "scenario/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const quadtrack::scenario::Scenario scenario =
        quadtrack::scenario::parseScenario(std::string(quadtrack::fuzz::asText(data, size)), "fuzz.yaml");
    (void)scenario.faults.any();
  } catch (const quadtrack::common::InputError& error) {
    quadtrack::fuzz::noteRejected(error);
  }
  return 0;
}
