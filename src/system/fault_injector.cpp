#include "system/fault_injector.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "common/random_draws.hpp"

namespace quadtrack::system {
namespace {

// The draws' streams: one per decision, so that no two decisions share a number.
enum Stream : std::uint64_t {
  kStereoDrop = 1,
  kTagDrop,
  kImuOutlier,
  kImuSpike,  // six normal draws per reading: indices 6k..6k+5 (Box-Muller pairs use two streams)
  kImuSpikePair,
  kGhost,
  kGhostPlace,
  kImuJitter,
  kImuJitterPair,
  kStereoJitter,
  kStereoJitterPair,
};

// The spike of an outlier reading, per axis (see the header).
constexpr double kSpikeAccel_m_s2 = 50.0;
constexpr double kSpikeGyro_rad_s = 5.0;

}  // namespace

bool inAnyWindow(const std::vector<scenario::TimeWindow>& windows, double t_s) {
  for (const scenario::TimeWindow& window : windows) {
    if (window.contains(t_s)) return true;
  }
  return false;
}

FaultInjector::FaultInjector(const scenario::FaultSpec& spec, std::uint64_t seed)
    : spec_(spec), seed_key_(common::mixBits(seed * 0x9e3779b97f4a7c15ULL + 23)) {}

double FaultInjector::uniform(std::uint64_t stream, std::uint64_t index) const {
  const std::uint64_t bits = common::mixBits(seed_key_ ^ common::mixBits((stream << 56) ^ index));
  return static_cast<double>(bits >> 11) * 0x1.0p-53;  // [0, 1)
}

// A standard normal draw (Box-Muller on two uniforms of the stream and its pair).
double FaultInjector::normal(std::uint64_t stream, std::uint64_t index) const {
  const double u1 = 1.0 - uniform(stream, index);  // (0, 1]
  const double u2 = uniform(stream + 1, index);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

FrameLoss FaultInjector::cameraFrame(CameraStream stream, std::uint64_t frame, double t_s) const {
  if (inAnyWindow(spec_.camera.blackouts, t_s)) return FrameLoss::kBlackout;
  const double p = spec_.camera.drop_probability;
  if (p > 0.0 && uniform(stream == CameraStream::kStereo ? kStereoDrop : kTagDrop, frame) < p) return FrameLoss::kDropped;
  return FrameLoss::kNone;
}

bool FaultInjector::imuGap(double t_s) const { return inAnyWindow(spec_.imu.gaps, t_s); }

common::ImuSample FaultInjector::imuReading(const common::ImuSample& sample, std::uint64_t index, bool* spiked) const {
  *spiked = spec_.imu.outlier_probability > 0.0 && uniform(kImuOutlier, index) < spec_.imu.outlier_probability;
  if (!*spiked) return sample;
  common::ImuSample corrupted = sample;
  for (int axis = 0; axis < 3; ++axis) {
    corrupted.accel_imu[axis] += kSpikeAccel_m_s2 * normal(kImuSpike, 6 * index + axis);
    corrupted.gyro_imu[axis] += kSpikeGyro_rad_s * normal(kImuSpike, 6 * index + 3 + axis);
  }
  return corrupted;
}

bool FaultInjector::tagOccluded(double t_s) const { return inAnyWindow(spec_.tag.occlusions, t_s); }

std::optional<Eigen::Vector3d> FaultInjector::ghostTag(std::uint64_t frame) const {
  const double rate = spec_.tag.false_detection_rate;
  if (!(rate > 0.0) || uniform(kGhost, frame) >= rate) return std::nullopt;
  return Eigen::Vector3d(uniform(kGhostPlace, 3 * frame), uniform(kGhostPlace, 3 * frame + 1),
                         uniform(kGhostPlace, 3 * frame + 2));
}

bool FaultInjector::vioResetDue(double after_s, double up_to_s) const {
  for (const double t_s : spec_.vio.resets) {
    if (t_s > after_s && t_s <= up_to_s) return true;
  }
  return false;
}

std::int64_t FaultInjector::jitterNs(std::uint64_t stream, std::uint64_t index) const {
  if (!(spec_.clock.jitter_ms > 0.0)) return 0;
  return std::llround(spec_.clock.jitter_ms * 1e6 * normal(stream, index));
}

std::int64_t FaultInjector::imuStampJitterNs(std::uint64_t index) const { return jitterNs(kImuJitter, index); }

std::int64_t FaultInjector::stereoStampJitterNs(std::uint64_t index) const { return jitterNs(kStereoJitter, index); }

std::vector<FaultTransition> FaultInjector::transitions(double after_s, double up_to_s) const {
  std::vector<FaultTransition> found;
  const auto add = [&](const std::vector<scenario::TimeWindow>& windows, const std::string& kind, const char* what) {
    for (const scenario::TimeWindow& w : windows) {
      if (w.start_s > after_s && w.start_s <= up_to_s) {
        found.push_back({w.start_s, kind, fmt::format("{} from {:.3f} s to {:.3f} s", what, w.start_s, w.end_s)});
      }
      if (w.end_s > after_s && w.end_s <= up_to_s) {
        found.push_back({w.end_s, kind + "_end", fmt::format("{} over after {:.3f} s", what, w.end_s - w.start_s)});
      }
    }
  };
  add(spec_.camera.blackouts, "fault_camera_blackout", "every camera's frames lost");
  add(spec_.imu.gaps, "fault_imu_gap", "no IMU readings");
  add(spec_.tag.occlusions, "fault_tag_occlusion", "the tag covered");
  std::stable_sort(found.begin(), found.end(), [](const auto& a, const auto& b) { return a.t_s < b.t_s; });
  return found;
}

}  // namespace quadtrack::system
