#pragma once
// Merges a separate accelerometer and gyroscope stream (realsense2_camera's /camera/accel/sample
// and /camera/gyro/sample) into 6-axis readings at the gyroscope's stamps, the accelerometer
// linearly interpolated between its two readings around each gyroscope stamp: what
// realsense2_camera publishes on /camera/imu with unite_imu_method:=linear_interpolation.
// Plain C++ (no ROS types); also compiled by the C++17 node_io.cpp.

#include <cstddef>
#include <cstdint>
#include <deque>
#include <vector>

#include <Eigen/Core>

#include "common/imu_sample.hpp"

namespace quadtrack::ros {

/// Accelerometer and gyroscope readings in, united readings out, in gyroscope-stamp order.
///
/// The two streams may arrive interleaved in any order (two topics, two connections): a
/// gyroscope reading waits until an accelerometer reading at or after its stamp has arrived,
/// and is then interpolated between the last accelerometer reading at or before it and the
/// first at or after it (the accelerometer reading itself when the stamps are equal).
/// Gyroscope readings before the first accelerometer reading cannot be interpolated and are
/// dropped, as realsense2_camera drops them; so are readings whose stamp does not follow the
/// previous one of their stream. Waiting gyroscope readings are bounded (`max_pending`): when
/// the accelerometer stops, the oldest are dropped. Every drop is counted.
/// Not thread-safe: call from one thread (NodeIo's IMU thread).
class ImuMerger {
 public:
  /// What was dropped, and why.
  struct Counts {
    std::uint64_t merged = 0;             ///< readings produced
    std::uint64_t gyro_before_accel = 0;  ///< gyroscope readings older than the first accelerometer reading
    std::uint64_t gyro_out_of_order = 0;  ///< stamp not after the previous gyroscope reading
    std::uint64_t accel_out_of_order = 0; ///< stamp not after the previous accelerometer reading
    std::uint64_t gyro_overflow = 0;      ///< oldest waiting gyroscope readings dropped (max_pending)
  };

  /// `max_pending`: gyroscope readings that may wait for the accelerometer (default: 1 s at 400 Hz).
  explicit ImuMerger(std::size_t max_pending = 400);

  /// An accelerometer reading (m/s²) at t_ns; returns the readings it completes, oldest first.
  std::vector<common::ImuSample> addAccel(std::int64_t t_ns, const Eigen::Vector3d& accel);
  /// A gyroscope reading (rad/s) at t_ns; returns the readings it completes (zero or one).
  std::vector<common::ImuSample> addGyro(std::int64_t t_ns, const Eigen::Vector3d& gyro);

  const Counts& counts() const { return counts_; }
  /// Gyroscope readings waiting for a later accelerometer reading.
  std::size_t pending() const { return pending_gyro_.size(); }

 private:
  struct Reading {
    std::int64_t t_ns = 0;
    Eigen::Vector3d value = Eigen::Vector3d::Zero();
  };
  void drain(std::vector<common::ImuSample>& out);

  std::size_t max_pending_;
  std::deque<Reading> accel_;         // the last accelerometer reading at or before the oldest gyro still to come, and later ones
  std::deque<Reading> pending_gyro_;  // increasing stamps
  bool have_gyro_ = false;
  std::int64_t last_gyro_ns_ = 0;
  Counts counts_;
};

}  // namespace quadtrack::ros
