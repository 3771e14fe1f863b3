#include "vio/trajectory_file.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include <fmt/format.h>

#include "common/file_io.hpp"
#include "common/input_error.hpp"
#include "vio/euroc_dataset.hpp"

namespace quadtrack::vio {
namespace {

namespace fs = std::filesystem;

constexpr double kUnitQuaternionTolerance = 1e-3;
/// 2^63: a time's nanoseconds must be below it to fit StampedPose::t_ns (±9.22e9 s, the
/// year 2262). A larger time (most likely nanoseconds written as seconds) is an error:
/// std::llround's result is unspecified there (glibc's: INT64_MIN for every such time).
constexpr double kInt64Limit = 9223372036854775808.0;

[[noreturn]] void fail(const fs::path& file, std::size_t line, const std::string& what) {
  throw common::InputError(fmt::format("{}:{}: {}", file.string(), line, what));
}

StampedPose parseTumLine(const std::string& text, const fs::path& file, std::size_t line) {
  std::istringstream in(text);
  double values[8];
  for (double& value : values) {
    if (!(in >> value) || !std::isfinite(value)) fail(file, line, "expected eight finite numbers: t x y z qx qy qz qw");
  }
  std::string rest;
  if (in >> rest) fail(file, line, fmt::format("expected eight numbers, found more ('{}')", rest));
  if (!(std::abs(values[0] * 1e9) < kInt64Limit)) {
    fail(file, line, fmt::format("time {:g} s is out of range: expected seconds within ±9.22e9 (nanoseconds?)", values[0]));
  }
  StampedPose pose;
  pose.t_ns = std::llround(values[0] * 1e9);
  pose.p_world_body = Eigen::Vector3d(values[1], values[2], values[3]);
  const Eigen::Quaterniond q(values[7], values[4], values[5], values[6]);
  if (std::abs(q.norm() - 1.0) > kUnitQuaternionTolerance) {
    fail(file, line, fmt::format("expected a unit quaternion qx qy qz qw, its norm is {}", q.norm()));
  }
  pose.q_world_body = q.normalized();
  return pose;
}

}  // namespace

std::vector<StampedPose> readTumTrajectory(const fs::path& file, TrajectoryReadStats* stats) {
  std::ifstream in(file);
  if (!in) throw common::InputError(fmt::format("{}: cannot open the trajectory file", file.string()));
  std::vector<StampedPose> poses;
  std::string text;
  for (std::size_t line = 1; std::getline(in, text); ++line) {
    const std::size_t first = text.find_first_not_of(" \t\r");
    if (first == std::string::npos || text[first] == '#') continue;
    const StampedPose pose = parseTumLine(text, file, line);
    if (!poses.empty() && pose.t_ns < poses.back().t_ns) {
      fail(file, line, fmt::format("times must not decrease ({:.9f} s after {:.9f} s)", pose.t_ns * 1e-9, poses.back().t_ns * 1e-9));
    }
    if (!poses.empty() && pose.t_ns == poses.back().t_ns) {
      if (stats != nullptr) ++stats->repeated_stamps_dropped;
      continue;
    }
    poses.push_back(pose);
  }
  return poses;
}

std::vector<StampedPose> readTrajectory(const fs::path& path, TrajectoryReadStats* stats) {
  std::error_code ec;
  fs::path csv;
  if (fs::is_directory(path, ec)) {
    csv = path / "mav0" / "state_groundtruth_estimate0" / "data.csv";
    if (!fs::is_regular_file(csv, ec)) {
      throw common::InputError(fmt::format("{}: a folder, but without mav0/state_groundtruth_estimate0/data.csv", path.string()));
    }
  } else if (path.extension() == ".csv") {
    csv = path;
  }
  if (csv.empty()) return readTumTrajectory(path, stats);
  std::vector<StampedPose> poses;
  for (const GroundTruthState& state : readEurocGroundTruth(csv)) poses.push_back({state.t_ns, state.p_world_body, state.q_world_body});
  return poses;
}

void writeTumTrajectory(const fs::path& file, const std::vector<StampedPose>& poses) {
  std::string text = "# t x y z qx qy qz qw\n";
  for (const StampedPose& pose : poses) {
    const Eigen::Quaterniond& q = pose.q_world_body;
    // Unsigned: -INT64_MIN does not fit an int64 (a EuRoC stamp may be any int64).
    const std::uint64_t magnitude_ns =
        pose.t_ns < 0 ? 0 - static_cast<std::uint64_t>(pose.t_ns) : static_cast<std::uint64_t>(pose.t_ns);
    text += fmt::format("{}{}.{:09d} {:.9f} {:.9f} {:.9f} {:.9f} {:.9f} {:.9f} {:.9f}\n", pose.t_ns < 0 ? "-" : "",
                        magnitude_ns / 1'000'000'000, magnitude_ns % 1'000'000'000, pose.p_world_body.x(),
                        pose.p_world_body.y(), pose.p_world_body.z(), q.x(), q.y(), q.z(), q.w());
  }
  common::writeFileAtomic(file.string(), text);
}

}  // namespace quadtrack::vio
