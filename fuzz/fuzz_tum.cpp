// vio::readTumTrajectory on a TUM trajectory (`t x y z qx qy qz qw`), through a scratch
// file; what it read is then written with writeTumTrajectory and read again, as `quadtrack
// convert` does, which must give the same poses. Documented error: common::InputError (of
// the first read only).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "common/input_error.hpp"
#include "fuzz_support.hpp"
#include "vio/trajectory_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace vio = quadtrack::vio;
  const auto path = quadtrack::fuzz::writeScratchFile("trajectory.tum", quadtrack::fuzz::asText(data, size));
  std::vector<vio::StampedPose> poses;
  try {
    vio::TrajectoryReadStats stats;
    poses = vio::readTumTrajectory(path, &stats);
  } catch (const quadtrack::common::InputError& error) {
    quadtrack::fuzz::noteRejected(error);
    return 0;
  }
  // The copy must read (whatever the writer writes, the reader accepts), with the same
  // stamps to within the text's precision (seconds as a decimal, read into a double: a
  // stamp may move by a few of its ulps, and two stamps an ulp apart may then coincide).
  const auto copy = quadtrack::fuzz::scratchFolder() / "copy.tum";
  vio::writeTumTrajectory(copy, poses);
  vio::TrajectoryReadStats again_stats;
  const std::vector<vio::StampedPose> again = vio::readTumTrajectory(copy, &again_stats);
  if (again.size() + again_stats.repeated_stamps_dropped != poses.size()) std::abort();
  if (again_stats.repeated_stamps_dropped == 0) {
    for (std::size_t i = 0; i < poses.size(); ++i) {
      const double t = static_cast<double>(poses[i].t_ns);
      if (std::abs(static_cast<double>(again[i].t_ns) - t) > std::abs(t) * 1e-15 + 1.0) std::abort();
    }
  }
  return 0;
}
