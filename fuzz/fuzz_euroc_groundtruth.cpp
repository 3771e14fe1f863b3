// vio::readEurocGroundTruth on a state_groundtruth_estimate0/data.csv, through a scratch
// file. Documented error: common::InputError.
#include <cstddef>
#include <cstdint>

#include "common/input_error.hpp"
#include "fuzz_support.hpp"
#include "vio/euroc_dataset.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = quadtrack::fuzz::writeScratchFile("data.csv", quadtrack::fuzz::asText(data, size));
  try {
    (void)quadtrack::vio::readEurocGroundTruth(path);
  } catch (const quadtrack::common::InputError& error) {
    quadtrack::fuzz::noteRejected(error);
  }
  return 0;
}
