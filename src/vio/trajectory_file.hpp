#pragma once
// Stamped pose trajectories on disk: TUM files (`t x y z qx qy qz qw`, t in seconds), which
// evo and rpg_trajectory_evaluation read, and EuRoC ground truth (data.csv, t in ns).

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <vector>

#include <Eigen/Geometry>

namespace quadtrack::vio {

/// The body's pose in the world frame at one instant.
struct StampedPose {
  std::int64_t t_ns = 0;
  Eigen::Vector3d p_world_body = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_world_body = Eigen::Quaterniond::Identity();
};

/// What a reader left out of the file it read.
struct TrajectoryReadStats {
  /// Poses dropped because their time stamp repeats the previous pose's (an estimator that
  /// re-publishes a refined pose writes such lines); the first pose of each stamp is kept.
  std::size_t repeated_stamps_dropped = 0;
};

/// Reads a TUM file: '#' comments and blank lines skipped, eight numbers per line, times
/// non-decreasing (a repeated stamp keeps its first pose, counted in `stats` when given),
/// unit quaternions (normalised when within 1e-3). Throws common::InputError naming the
/// file, line and what was expected, also for a time that goes backwards.
std::vector<StampedPose> readTumTrajectory(const std::filesystem::path& file, TrajectoryReadStats* stats = nullptr);

/// Reads a trajectory by its kind: a EuRoC folder (its mav0 ground truth), a EuRoC
/// ground-truth .csv, or else a TUM file. Throws common::InputError as the readers do.
std::vector<StampedPose> readTrajectory(const std::filesystem::path& path, TrajectoryReadStats* stats = nullptr);

/// Writes a TUM file (nanosecond times as seconds with 9 decimals), atomically.
void writeTumTrajectory(const std::filesystem::path& file, const std::vector<StampedPose>& poses);

}  // namespace quadtrack::vio
