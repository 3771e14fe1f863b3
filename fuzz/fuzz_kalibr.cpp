// Kalibr's camchain-imucam.yaml and imu.yaml readers, both on each input (a file is one or
// the other; the wrong reader fails early), through a scratch file, with their warnings.
// Documented error: common::InputError.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "common/input_error.hpp"
#include "fuzz_support.hpp"
#include "vio/kalibr_calibration.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = quadtrack::fuzz::writeScratchFile("kalibr.yaml", quadtrack::fuzz::asText(data, size));
  std::vector<std::string> warnings;
  try {
    (void)quadtrack::vio::readKalibrCameraChain(path, &warnings);
  } catch (const quadtrack::common::InputError& error) {
    quadtrack::fuzz::noteRejected(error);
  }
  try {
    (void)quadtrack::vio::readKalibrImu(path, &warnings);
  } catch (const quadtrack::common::InputError& error) {
    quadtrack::fuzz::noteRejected(error);
  }
  return 0;
}
