#pragma once
// The faults of a scenario's `faults:` section (issue 23) as decisions at each sensor
// reading of the closed loop: which camera frames are lost, which IMU readings are missing
// or spiked, where a ghost tag appears, when the tag is covered, when the VIO is restarted
// and how much the sensors' stamps jitter. Every decision is a counter-based draw from the
// seed, the stream and the reading's index (common::mixBits), never a shared generator:
// a fault set leaves the run's other random streams, and its other faults, as they were,
// and the decisions do not depend on the order they are asked in.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "common/imu_sample.hpp"
#include "scenario/scenario.hpp"

namespace quadtrack::system {

/// A camera stream of the rig.
enum class CameraStream { kStereo, kTag };

/// Why a camera frame did not arrive.
enum class FrameLoss { kNone, kDropped, kBlackout };

/// The start or end of a fault window, for events.csv.
struct FaultTransition {
  double t_s = 0.0;
  std::string kind;    ///< e.g. "fault_camera_blackout", "fault_camera_blackout_end"
  std::string detail;
};

/// Decides the faults of one run.
class FaultInjector {
 public:
  /// `spec` is a parsed (valid) fault section; `seed` is the scenario's.
  FaultInjector(const scenario::FaultSpec& spec, std::uint64_t seed);

  const scenario::FaultSpec& spec() const { return spec_; }

  /// Whether frame `frame` of `stream`, taken at mission time t_s, is lost, and why.
  FrameLoss cameraFrame(CameraStream stream, std::uint64_t frame, double t_s) const;
  /// Whether the IMU delivers no reading at mission time t_s.
  bool imuGap(double t_s) const;
  /// Reading `index` as the IMU gives it: spiked on every axis when it is an outlier
  /// (accelerometer N(0, 50 m/s²), gyroscope N(0, 5 rad/s) added per axis: a corrupted
  /// word on the IMU's bus), otherwise unchanged; `spiked` says which.
  common::ImuSample imuReading(const common::ImuSample& sample, std::uint64_t index, bool* spiked) const;
  /// Whether the tag is covered at mission time t_s.
  bool tagOccluded(double t_s) const;
  /// For tag-camera frame `frame`: nullopt, or where in the image a ghost tag with the
  /// target's id appears, as fractions of the width and height, and its heading draw in [0, 1).
  std::optional<Eigen::Vector3d> ghostTag(std::uint64_t frame) const;
  /// Whether a VIO reset falls in (after_s, up_to_s].
  bool vioResetDue(double after_s, double up_to_s) const;
  /// The stamp error of reading `index` of the IMU (stream kImu) or of stereo pair `index`, ns.
  std::int64_t imuStampJitterNs(std::uint64_t index) const;
  std::int64_t stereoStampJitterNs(std::uint64_t index) const;

  /// The windows (camera blackouts, IMU gaps, tag occlusions) that start or end in
  /// (after_s, up_to_s], in time order.
  std::vector<FaultTransition> transitions(double after_s, double up_to_s) const;

 private:
  double uniform(std::uint64_t stream, std::uint64_t index) const;
  double normal(std::uint64_t stream, std::uint64_t index) const;
  std::int64_t jitterNs(std::uint64_t stream, std::uint64_t index) const;

  scenario::FaultSpec spec_;
  std::uint64_t seed_key_;
};

/// Whether t_s lies in one of the windows.
bool inAnyWindow(const std::vector<scenario::TimeWindow>& windows, double t_s);

}  // namespace quadtrack::system
