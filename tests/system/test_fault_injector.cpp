// The fault injector's decisions: as often as the section asks (within binomial bounds),
// inside the windows and nowhere else, the same for the same seed whatever the order they
// are asked in, and independent of each other.

#include <gtest/gtest.h>

#include <cmath>

#include "system/fault_injector.hpp"

namespace quadtrack::system {
namespace {

// Within 5 standard deviations of n·p: a bound a correct injector misses once in 3·10⁶ runs.
void expectBinomial(int count, int n, double p) {
  const double expected = n * p;
  EXPECT_NEAR(count, expected, 5.0 * std::sqrt(expected * (1.0 - p)) + 1.0) << count << " of " << n;
}

scenario::FaultSpec everyFault() {
  scenario::FaultSpec spec;
  spec.camera = {0.1, {{12.0, 13.5}}};
  spec.imu = {{{20.0, 20.3}}, 0.01};
  spec.tag = {0.05, {{5.0, 7.0}}};
  spec.vio.resets = {15.0};
  spec.clock.jitter_ms = 2.0;
  return spec;
}

TEST(FaultInjector, DropsFramesAtTheirProbabilityAndBlacksOutItsWindows) {
  const FaultInjector faults(everyFault(), 7);
  constexpr int kFrames = 30000;
  int dropped = 0;
  for (int k = 0; k < kFrames; ++k) {
    const double t_s = 100.0 + k / 30.0;  // after every window
    if (faults.cameraFrame(CameraStream::kStereo, k, t_s) == FrameLoss::kDropped) ++dropped;
  }
  expectBinomial(dropped, kFrames, 0.1);
  EXPECT_EQ(faults.cameraFrame(CameraStream::kTag, 1, 12.0), FrameLoss::kBlackout);
  EXPECT_EQ(faults.cameraFrame(CameraStream::kStereo, 1, 13.49), FrameLoss::kBlackout);
  EXPECT_NE(faults.cameraFrame(CameraStream::kStereo, 1, 13.5), FrameLoss::kBlackout);
  // The two streams draw apart: their drops are not the same frames.
  int both = 0;
  for (int k = 0; k < kFrames; ++k) {
    both += faults.cameraFrame(CameraStream::kStereo, k, 100.0) == FrameLoss::kDropped &&
            faults.cameraFrame(CameraStream::kTag, k, 100.0) == FrameLoss::kDropped;
  }
  expectBinomial(both, kFrames, 0.01);
}

TEST(FaultInjector, SpikesImuReadingsOnEveryAxisAndLeavesTheOthersExact) {
  const FaultInjector faults(everyFault(), 7);
  common::ImuSample sample;
  sample.t_ns = 5;
  sample.accel_imu = Eigen::Vector3d(0.1, -0.2, 9.81);
  sample.gyro_imu = Eigen::Vector3d(0.01, 0.02, -0.03);
  constexpr int kReadings = 100000;
  int spiked_count = 0;
  double accel_square_sum = 0.0;
  for (int k = 0; k < kReadings; ++k) {
    bool spiked = false;
    const common::ImuSample reading = faults.imuReading(sample, k, &spiked);
    EXPECT_EQ(reading.t_ns, sample.t_ns);
    if (!spiked) {
      EXPECT_EQ(reading.accel_imu, sample.accel_imu);
      EXPECT_EQ(reading.gyro_imu, sample.gyro_imu);
      continue;
    }
    ++spiked_count;
    accel_square_sum += (reading.accel_imu - sample.accel_imu).squaredNorm() / 3.0;
    EXPECT_NE(reading.gyro_imu, sample.gyro_imu);
  }
  expectBinomial(spiked_count, kReadings, 0.01);
  // The spike's std. dev. per axis is 50 m/s²: within 20 % over ~3000 draws.
  EXPECT_NEAR(std::sqrt(accel_square_sum / spiked_count), 50.0, 10.0);
  EXPECT_TRUE(faults.imuGap(20.0));
  EXPECT_TRUE(faults.imuGap(20.29));
  EXPECT_FALSE(faults.imuGap(20.3));
  EXPECT_FALSE(faults.imuGap(19.99));
}

TEST(FaultInjector, GhostTagsComeAtTheirRateAnywhereInTheImage) {
  const FaultInjector faults(everyFault(), 11);
  constexpr int kFrames = 40000;
  int ghosts = 0;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int k = 0; k < kFrames; ++k) {
    const std::optional<Eigen::Vector3d> ghost = faults.ghostTag(k);
    if (!ghost) continue;
    ++ghosts;
    EXPECT_TRUE((ghost->array() >= 0.0).all() && (ghost->array() < 1.0).all()) << ghost->transpose();
    sum += *ghost;
  }
  expectBinomial(ghosts, kFrames, 0.05);
  // Uniform draws: each mean 1/2 within 5 standard errors (1/√12 per draw).
  EXPECT_TRUE(((sum / ghosts).array() - 0.5).abs().maxCoeff() < 5.0 / std::sqrt(12.0 * ghosts)) << (sum / ghosts).transpose();
  EXPECT_TRUE(faults.tagOccluded(6.0));
  EXPECT_FALSE(faults.tagOccluded(7.0));
}

TEST(FaultInjector, ResetsAndWindowsStrikeOnceAtTheirTimes) {
  const FaultInjector faults(everyFault(), 7);
  int resets = 0;
  std::vector<FaultTransition> transitions;
  for (int k = 0; k <= 4000; ++k) {  // 40 s of 10 ms steps, as the loop asks
    const double after_s = k == 0 ? -1.0 : (k - 1) * 0.01;
    resets += faults.vioResetDue(after_s, k * 0.01);
    for (const FaultTransition& t : faults.transitions(after_s, k * 0.01)) transitions.push_back(t);
  }
  EXPECT_EQ(resets, 1);
  ASSERT_EQ(transitions.size(), 6U);
  const std::vector<std::pair<double, std::string>> expected = {
      {5.0, "fault_tag_occlusion"},   {7.0, "fault_tag_occlusion_end"}, {12.0, "fault_camera_blackout"},
      {13.5, "fault_camera_blackout_end"}, {20.0, "fault_imu_gap"},  {20.3, "fault_imu_gap_end"}};
  for (std::size_t k = 0; k < expected.size(); ++k) {
    EXPECT_DOUBLE_EQ(transitions[k].t_s, expected[k].first);
    EXPECT_EQ(transitions[k].kind, expected[k].second);
  }
}

TEST(FaultInjector, JitterHasItsStandardDeviationAndNoBias) {
  const FaultInjector faults(everyFault(), 3);
  constexpr int kStamps = 50000;
  double sum = 0.0;
  double square_sum = 0.0;
  for (int k = 0; k < kStamps; ++k) {
    const double jitter_ms = faults.imuStampJitterNs(k) * 1e-6;
    sum += jitter_ms;
    square_sum += jitter_ms * jitter_ms;
  }
  const double mean = sum / kStamps;
  EXPECT_NEAR(mean, 0.0, 5.0 * 2.0 / std::sqrt(kStamps));
  EXPECT_NEAR(std::sqrt(square_sum / kStamps - mean * mean), 2.0, 0.05);  // std. error of σ̂: σ/√(2n) = 0.006 ms
  EXPECT_NE(faults.imuStampJitterNs(1), faults.stereoStampJitterNs(1));
  EXPECT_EQ(FaultInjector({}, 3).imuStampJitterNs(1), 0);
}

TEST(FaultInjector, DecisionsDependOnTheSeedAndTheReadingOnly) {
  const FaultInjector a(everyFault(), 42);
  const FaultInjector b(everyFault(), 42);
  const FaultInjector other_seed(everyFault(), 43);
  // Without the other faults, the drops are the same frames: a fault set leaves the others.
  scenario::FaultSpec drops_only;
  drops_only.camera.drop_probability = 0.1;
  const FaultInjector alone(drops_only, 42);
  int differ = 0;
  for (int k = 999; k >= 0; --k) {  // asked backwards: no hidden state
    const FrameLoss loss = a.cameraFrame(CameraStream::kTag, k, 50.0);
    EXPECT_EQ(loss, b.cameraFrame(CameraStream::kTag, k, 50.0));
    EXPECT_EQ(loss, alone.cameraFrame(CameraStream::kTag, k, 50.0));
    differ += loss != other_seed.cameraFrame(CameraStream::kTag, k, 50.0);
    EXPECT_EQ(a.ghostTag(k).has_value(), b.ghostTag(k).has_value());
  }
  EXPECT_GT(differ, 50);  // about 18 % of the frames differ between seeds
}

TEST(FaultInjector, NoFaultsDecideNothing) {
  const FaultInjector faults({}, 1);
  common::ImuSample sample;
  sample.accel_imu = Eigen::Vector3d(1, 2, 3);
  for (int k = 0; k < 1000; ++k) {
    EXPECT_EQ(faults.cameraFrame(CameraStream::kStereo, k, k * 0.033), FrameLoss::kNone);
    EXPECT_FALSE(faults.ghostTag(k).has_value());
    bool spiked = true;
    EXPECT_EQ(faults.imuReading(sample, k, &spiked).accel_imu, sample.accel_imu);
    EXPECT_FALSE(spiked);
  }
  EXPECT_TRUE(faults.transitions(-1.0, 1e6).empty());
  EXPECT_FALSE(faults.vioResetDue(-1.0, 1e6));
}

}  // namespace
}  // namespace quadtrack::system
