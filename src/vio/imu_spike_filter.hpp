#pragma once
// Removes isolated spikes from an IMU stream (a corrupted word on the IMU's bus, issue 23):
// a reading that jumps from the last good one by more than a vehicle's motion and vibration
// can change between two readings is held back; the next reading decides. If it agrees with
// the held one, the change was real and both go on (one reading late); if it agrees with the
// last good one, the held reading was a spike and is dropped. Readings that pass are never
// changed, so a clean stream comes out exactly as it went in.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "common/imu_sample.hpp"

namespace quadtrack::vio {

/// Thresholds of ImuSpikeFilter.
struct ImuSpikeFilterOptions {
  /// |Δ specific force| between consecutive readings above which one is suspect, m/s². A
  /// quadrotor's jerk (tens of m/s³) changes it by a fraction of 1 m/s² in a 5 ms period; rotor
  /// vibration of a few m/s² RMS (simulation.imu.vibration_acceleration) by a few times that.
  double max_accel_step_m_s2 = 20.0;
  /// |Δ angular rate| between consecutive readings above which one is suspect, rad/s
  /// (angular accelerations of 50 rad/s² change it by 0.25 rad/s in 5 ms).
  double max_gyro_step_rad_s = 3.0;

  /// False, with a message naming the option, for a threshold that is not finite and > 0.
  bool isValid(std::string* error) const;
};

/// The filter over one stream; feed readings in time order.
class ImuSpikeFilter {
 public:
  /// Throws std::invalid_argument for invalid options.
  explicit ImuSpikeFilter(const ImuSpikeFilterOptions& options = {});

  /// The readings released by this one, in order (none, one, or the held one and this).
  std::vector<common::ImuSample> push(const common::ImuSample& sample);
  /// Readings dropped as spikes so far.
  int rejected() const { return rejected_; }

 private:
  bool agrees(const common::ImuSample& a, const common::ImuSample& b) const;

  ImuSpikeFilterOptions options_;
  std::optional<common::ImuSample> last_good_;
  std::optional<common::ImuSample> held_;
  int rejected_ = 0;
};

}  // namespace quadtrack::vio
