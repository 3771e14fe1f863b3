// Each fault of a scenario's `faults:` section in the closed loop (issue 23): its effect
// (frames, readings or the estimator lost, ghost tags) and the loop's answer. The loop keeps a
// safe state (no collision, every setpoint finite), the pursuit learns of a loss even with no
// frames coming, ghost tags are gated out and pull nothing, and the loop recovers when the
// fault ends (summary.json's recovery times).

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "scenario/scenario.hpp"
#include "system/run_metrics.hpp"
#include "system/tracking_loop.hpp"
#include "support/sanitizer.hpp"

namespace quadtrack::system {
namespace {

struct Recorder : LoopObserver {
  void onSample(const LoopSample& sample) override { samples.push_back(sample); }
  void onEvent(const LoopEvent& event) override { events.push_back(event); }
  void onReplan(const ReplanRecord&) override {}
  int count(const std::string& kind) const {
    int n = 0;
    for (const LoopEvent& event : events) n += event.kind == kind;
    return n;
  }
  // The first event of a kind at or after t_s, or nullptr.
  const LoopEvent* firstAfter(const std::string& kind, double t_s) const {
    for (const LoopEvent& event : events) {
      if (event.kind == kind && event.t_s >= t_s) return &event;
    }
    return nullptr;
  }
  std::vector<LoopSample> samples;
  std::vector<LoopEvent> events;
};

struct FaultRun {
  Recorder recorder;
  RunSummary summary;
  LoopOutcome outcome;
};

FaultRun fly(scenario::Scenario s, const scenario::FaultSpec& faults, TrackingLoopOptions options) {
  s.faults = faults;
  FaultRun run;
  RunMetrics metrics(s.name, s.seed);
  metrics.setFaults(s.faults);
  run.outcome = runTrackingLoop(s, options, {&metrics, &run.recorder});
  if (run.outcome.vio) metrics.setVioReport(*run.outcome.vio);
  metrics.setFaultCounts(run.outcome.faults);
  run.summary = metrics.summary(run.outcome.sim_time_s, 0.0, run.outcome.interrupted);
  return run;
}

TrackingLoopOptions truthLoop(double duration_s) {
  TrackingLoopOptions options;
  options.duration_s = duration_s;
  options.target = TargetSource::kTruth;
  options.odometry = OdometrySource::kTruth;
  return options;
}

// The safe state a fault must leave: the run went to its end, no collision, no setpoint or
// estimate that is not finite.
void expectSafe(const FaultRun& run, double duration_s) {
  EXPECT_FALSE(run.outcome.diverged);
  EXPECT_FALSE(run.outcome.interrupted);
  EXPECT_NEAR(run.outcome.sim_time_s, duration_s, 0.011);
  EXPECT_EQ(run.summary.collisions, 0);
  EXPECT_EQ(run.summary.nonfinite_setpoints, 0);
}

// The loop's lost timeout plus the replanning period after which the pursuit checks it.
double lostNoticedWithin_s() {
  const TrackingLoopOptions defaults;
  return defaults.lost_after_s + 1.0 / defaults.replan_rate_hz + 0.011;
}

TEST(FaultsInTheLoop, ACameraBlackoutIsNoticedAsALossAndRecoveredFrom) {
  const scenario::Scenario s = scenario::loadBuiltinScenario("paper_open_room");
  scenario::FaultSpec faults;
  faults.camera.blackouts = {{4.0, 6.0}};
  const FaultRun run = fly(s, faults, truthLoop(9.0));
  expectSafe(run, 9.0);
  // 60 tag frames at 30 Hz (the truth odometry renders no stereo pair).
  EXPECT_NEAR(run.outcome.faults.tag_frames_lost, 60, 1);
  EXPECT_EQ(run.outcome.faults.stereo_pairs_lost, 0);
  const LoopEvent* blackout = run.recorder.firstAfter("fault_camera_blackout", 0.0);
  ASSERT_NE(blackout, nullptr);
  EXPECT_DOUBLE_EQ(blackout->t_s, 4.0);
  // No frame comes, and yet the pursuit learns of the loss on its clock.
  const LoopEvent* lost = run.recorder.firstAfter("target_lost", 4.0);
  ASSERT_NE(lost, nullptr);
  EXPECT_LE(lost->t_s, 4.0 + lostNoticedWithin_s());
  EXPECT_NE(run.recorder.firstAfter("fault_camera_blackout_end", 6.0), nullptr);
  const LoopEvent* regained = run.recorder.firstAfter("target_regained", 6.0);
  ASSERT_NE(regained, nullptr);
  for (const LoopSample& sample : run.recorder.samples) {
    const bool in_blackout = sample.t_s >= 4.04 && sample.t_s < 6.0;
    EXPECT_FALSE(in_blackout && sample.target_visible) << sample.t_s;
  }
  // The UAV flew on the prediction and was still above the target when the frames came back.
  ASSERT_TRUE(run.summary.faults);
  ASSERT_EQ(run.summary.faults->windows.size(), 1U);
  ASSERT_TRUE(run.summary.faults->windows[0].recovery_s);
  EXPECT_LE(*run.summary.faults->windows[0].recovery_s, 0.1);
  EXPECT_EQ(run.summary.faults->unrecovered, 0);
}

TEST(FaultsInTheLoop, DroppedFramesThinTheMeasurementsButKeepTheTrack) {
  const scenario::Scenario s = scenario::loadBuiltinScenario("paper_open_room");
  const FaultRun clean = fly(s, {}, truthLoop(8.0));
  scenario::FaultSpec faults;
  faults.camera.drop_probability = 0.3;
  const FaultRun run = fly(s, faults, truthLoop(8.0));
  expectSafe(run, 8.0);
  // 241 frames, each dropped with p = 0.3: within 5 standard deviations (7.1 frames).
  EXPECT_NEAR(run.outcome.faults.tag_frames_lost, 0.3 * 241, 36);
  EXPECT_EQ(run.recorder.count("fault_camera_drop"), run.outcome.faults.tag_frames_lost);
  // Three frames in ten missing make no loss: the lost timeout is 15 frames.
  EXPECT_EQ(run.recorder.count("target_lost"), clean.recorder.count("target_lost"));
  // A lost frame is a frame without a measurement: 70 % of the clean run's visible steps,
  // within 5 standard deviations of the binomial fraction over its ~190 visible frames.
  const double visible_frames = clean.summary.target_visible_fraction * 241;
  EXPECT_NEAR(run.summary.target_visible_fraction, 0.7 * clean.summary.target_visible_fraction,
              5.0 * std::sqrt(0.3 * 0.7 / visible_frames) * clean.summary.target_visible_fraction);
  EXPECT_LT(run.summary.tracking_error_mean, clean.summary.tracking_error_mean + 0.03);
}

// Ghost tags at 30 % of the frames, also while the target is lost (an occlusion): each is
// gated out, none restarts the track, and the UAV flies as it does without them.
TEST(FaultsInTheLoop, GhostTagsAreGatedOutAndPullNothing) {
  const scenario::Scenario s = scenario::loadBuiltinScenario("paper_open_room");
  scenario::FaultSpec occluded;
  occluded.tag.occlusions = {{3.0, 5.0}};
  const FaultRun reference = fly(s, occluded, truthLoop(8.0));
  scenario::FaultSpec faults = occluded;
  faults.tag.false_detection_rate = 0.3;
  const FaultRun run = fly(s, faults, truthLoop(8.0));
  expectSafe(run, 8.0);
  EXPECT_NEAR(run.outcome.faults.ghost_tags, 0.3 * 241, 36);
  EXPECT_EQ(run.recorder.count("fault_tag_ghost"), run.outcome.faults.ghost_tags);
  // A ghost lies anywhere in a 2.7 m × 2 m footprint; the gate (χ²(3) at 0.99 on σ = 3 cm)
  // takes one only within about 10 cm of the prediction: a few in a hundred at most.
  EXPECT_LE(run.outcome.faults.ghost_tags_accepted, 2);
  // While lost, no ghost was taken for the target.
  const LoopEvent* lost = run.recorder.firstAfter("target_lost", 3.0);
  ASSERT_NE(lost, nullptr);
  const LoopEvent* regained = run.recorder.firstAfter("target_regained", lost->t_s);
  ASSERT_NE(regained, nullptr);
  EXPECT_GE(regained->t_s, 5.0);
  // The flight is the ghost-free one's but for a frame of re-acquisition: the UAV within
  // 5 cm of where it was without ghosts at every step.
  ASSERT_EQ(run.recorder.samples.size(), reference.recorder.samples.size());
  double largest_m = 0.0;
  for (std::size_t k = 0; k < run.recorder.samples.size(); ++k) {
    largest_m = std::max(largest_m, (run.recorder.samples[k].uav_truth.p_world -
                                     reference.recorder.samples[k].uav_truth.p_world).norm());
  }
  EXPECT_LT(largest_m, 0.05);
}

// The rendered tag camera: under the sanitizers (ten times slower) a shorter flight.
constexpr double kOcclusionStart_s = test::kUnderSanitizer ? 2.0 : 2.5;
constexpr double kOcclusionFlight_s = test::kUnderSanitizer ? 4.0 : 5.5;

TEST(FaultsInTheLoop, AnOccludedTagIsCoveredInTheImageAndRegained) {
  const scenario::Scenario s = scenario::loadBuiltinScenario("paper_open_room");
  scenario::FaultSpec faults;
  faults.tag.occlusions = {{kOcclusionStart_s, kOcclusionStart_s + 1.5}};
  TrackingLoopOptions options = truthLoop(kOcclusionFlight_s);
  options.target = TargetSource::kTag;
  const FaultRun run = fly(s, faults, options);
  expectSafe(run, kOcclusionFlight_s);
  EXPECT_NEAR(run.outcome.faults.tag_frames_occluded, 45, 1);
  // The detector finds no tag under the patch: not one measurement in the window.
  for (const LoopSample& sample : run.recorder.samples) {
    const bool covered = sample.t_s >= kOcclusionStart_s + 0.04 && sample.t_s < kOcclusionStart_s + 1.5;
    EXPECT_FALSE(covered && sample.target_visible) << sample.t_s;
  }
  const LoopEvent* lost = run.recorder.firstAfter("target_lost", kOcclusionStart_s);
  ASSERT_NE(lost, nullptr);
  EXPECT_LE(lost->t_s, kOcclusionStart_s + lostNoticedWithin_s());
  ASSERT_TRUE(run.summary.faults);
  ASSERT_EQ(run.summary.faults->windows.size(), 1U);
  ASSERT_TRUE(run.summary.faults->windows[0].recovery_s);
  EXPECT_LE(*run.summary.faults->windows[0].recovery_s, 0.5);
}

TEST(FaultsInTheLoop, AResetOfTheTruthOdometryIsAnEventAndNothingElse) {
  const scenario::Scenario s = scenario::loadBuiltinScenario("paper_open_room");
  const FaultRun clean = fly(s, {}, truthLoop(3.0));
  scenario::FaultSpec faults;
  faults.vio.resets = {1.0};
  const FaultRun run = fly(s, faults, truthLoop(3.0));
  EXPECT_EQ(run.recorder.count("fault_vio_reset"), 1);
  EXPECT_EQ(run.outcome.faults.vio_resets, 1);
  EXPECT_EQ(run.summary.tracking_error_mean, clean.summary.tracking_error_mean);
}

// The VIO's faults in one flight of the open room on its own estimate: a restart from
// nothing, a gap in the IMU's readings, spiked readings and jittered stamps. The sanitizers
// run the VIO about ten times slower: a shorter flight there.
constexpr double kVioFlight_s = test::kUnderSanitizer ? 4.0 : 9.0;
constexpr double kRestart_s = test::kUnderSanitizer ? 1.0 : 3.0;
constexpr double kGapStart_s = test::kUnderSanitizer ? 2.5 : 6.0;

class VioFaults : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    scenario::FaultSpec faults;
    faults.vio.resets = {kRestart_s};
    faults.imu.gaps = {{kGapStart_s, kGapStart_s + 0.3}};
    faults.imu.outlier_probability = 0.005;
    faults.clock.jitter_ms = 2.0;
    TrackingLoopOptions options;
    options.duration_s = kVioFlight_s;
    options.target = TargetSource::kTruth;
    run_ = new FaultRun(fly(scenario::loadBuiltinScenario("paper_open_room"), faults, options));
  }
  static void TearDownTestSuite() {
    delete run_;
    run_ = nullptr;
  }
  static FaultRun* run_;
};
FaultRun* VioFaults::run_ = nullptr;

TEST_F(VioFaults, TheLoopStaysSafe) {
  expectSafe(*run_, kVioFlight_s);
  ASSERT_TRUE(run_->summary.faults);
  EXPECT_EQ(run_->summary.faults->unrecovered, 0);
}

TEST_F(VioFaults, ARestartedVioInitialisesAgainInFlightOnTheMap) {
  const Recorder& log = run_->recorder;
  const LoopEvent* fault = log.firstAfter("fault_vio_reset", 0.0);
  ASSERT_NE(fault, nullptr);
  EXPECT_NEAR(fault->t_s, kRestart_s, 0.011);
  ASSERT_NE(log.firstAfter("vio_restart", fault->t_s), nullptr);
  ASSERT_NE(log.firstAfter("odometry_hold", fault->t_s), nullptr);
  const LoopEvent* recovered = log.firstAfter("vio_recovered", fault->t_s);
  ASSERT_NE(recovered, nullptr);
  ASSERT_TRUE(run_->outcome.vio);
  EXPECT_EQ(run_->outcome.vio->restarts, 1);
  // The moving initialiser needs a window of frames (10 at 30 Hz) and the latency: within 1 s.
  EXPECT_LT(recovered->t_s - fault->t_s, 1.0);
  // Re-registered on the IMU-propagated state, the estimate joins the map where it left it:
  // the controller's estimate within 15 cm of the truth from the restart to the IMU gap (the
  // dead reckoning over the initialisation drifts a few cm; the registration carries that on).
  double largest_m = 0.0;
  for (const LoopSample& sample : log.samples) {
    if (sample.t_s < fault->t_s || sample.t_s >= kGapStart_s) continue;
    largest_m = std::max(largest_m, (sample.uav_estimate.p_world - sample.uav_truth.p_world).norm());
  }
  EXPECT_LT(largest_m, 0.15);
}

TEST_F(VioFaults, AnImuGapIsBridged) {
  // 0.3 s of 200 Hz readings.
  EXPECT_NEAR(run_->outcome.faults.imu_readings_lost, 60, 1);
  const LoopEvent* gap = run_->recorder.firstAfter("fault_imu_gap", 0.0);
  ASSERT_NE(gap, nullptr);
  EXPECT_DOUBLE_EQ(gap->t_s, kGapStart_s);
  ASSERT_TRUE(run_->summary.faults);
  for (const FaultRecovery& window : run_->summary.faults->windows) {
    if (window.kind != "imu_gap") continue;
    ASSERT_TRUE(window.recovery_s);
    EXPECT_LT(*window.recovery_s, 1.0);
  }
}

TEST_F(VioFaults, ImuSpikesAreDroppedBeforeTheVioSeesThem) {
  const int injected = run_->outcome.faults.imu_outliers;
  EXPECT_GT(injected, 0);
  ASSERT_TRUE(run_->outcome.vio);
  // A spike passes only when it is smaller than the filter's thresholds (20 m/s² and 3 rad/s
  // against spikes of 50 m/s² and 5 rad/s per axis: about 1 % do); no clean reading is dropped
  // (the filter counts only what it drops).
  EXPECT_LE(run_->outcome.vio->imu_spikes_rejected, injected);
  EXPECT_GE(run_->outcome.vio->imu_spikes_rejected, injected - 1);
}

TEST_F(VioFaults, JitteredStampsKeepTheVioOnTheTruth) {
  ASSERT_TRUE(run_->summary.vio);
  EXPECT_EQ(run_->recorder.count("fault_clock_jitter"), 1);
  // 2 ms at up to 1 m/s is 2 mm a frame: the flown estimate within 10 cm RMS, the faults' effect included.
  EXPECT_LT(run_->summary.vio->position_error_rmse, 0.1);
  EXPECT_GT(run_->summary.vio->tracking_fraction, 0.8);
}

}  // namespace
}  // namespace quadtrack::system
