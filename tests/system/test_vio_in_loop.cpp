// The paper's system as one program: the UAV flies on its own VIO (rendered stereo pair,
// simulated IMU), the estimate reaches the loop after its latency, the numbers do not depend
// on the VIO's thread, and the loop holds while the odometry cannot be flown on.

#include <gtest/gtest.h>

#include <string>

#include <nlohmann/json.hpp>

#include "common/file_io.hpp"
#include "scenario/scenario.hpp"
#include "system/rig_cameras.hpp"
#include "system/run_metrics.hpp"
#include "system/sim_setup.hpp"
#include "system/tracking_loop.hpp"
#include "system/vio_odometry.hpp"
#include "support/sanitizer.hpp"

namespace quadtrack::system {
namespace {

// The sanitizers run the VIO about 10× slower: shorter flights there. The VIO initialises at
// about 0.35 s, so that 1 s still compares 20 of its estimates.
constexpr double kFlight_s = test::kUnderSanitizer ? 3.0 : 10.0;
constexpr double kComparedFlight_s = test::kUnderSanitizer ? 1.0 : 2.0;

struct Recorder : LoopObserver {
  void onSample(const LoopSample& sample) override { samples.push_back(sample); }
  void onEvent(const LoopEvent& event) override { events.push_back(event); }
  void onReplan(const ReplanRecord& replan) override { replan_times.push_back(replan.t_s); }
  const LoopEvent* first(const std::string& kind) const {
    for (const LoopEvent& event : events) {
      if (event.kind == kind) return &event;
    }
    return nullptr;
  }
  std::vector<LoopSample> samples;
  std::vector<LoopEvent> events;
  std::vector<double> replan_times;
};

TrackingLoopOptions vioOptions(double duration_s) {
  TrackingLoopOptions options;
  options.duration_s = duration_s;
  options.target = TargetSource::kTruth;  // the tag's path is the tracking loop's test
  EXPECT_EQ(options.odometry, OdometrySource::kVio);  // the default
  return options;
}

RunSummary summarise(const scenario::Scenario& s, const TrackingLoopOptions& options, Recorder* recorder) {
  RunMetrics metrics(s.name, s.seed);
  const LoopOutcome outcome = runTrackingLoop(s, options, {&metrics, recorder});
  EXPECT_FALSE(outcome.diverged);
  EXPECT_TRUE(outcome.vio.has_value());
  if (outcome.vio) metrics.setVioReport(*outcome.vio);
  return metrics.summary(outcome.sim_time_s, 0.0, outcome.interrupted);
}

TEST(VioInTheLoop, FliesTheOpenRoomOnItsOwnEstimate) {
  const scenario::Scenario s = scenario::loadBuiltinScenario("paper_open_room");
  Recorder recorder;
  const RunSummary summary = summarise(s, vioOptions(kFlight_s), &recorder);
  // It initialises during the warm-up before the mission (t < 0), the UAV hovering at its
  // start; the loop plans only once it tracks.
  const LoopEvent* initialised = recorder.first("vio_initialised");
  ASSERT_NE(initialised, nullptr);
  EXPECT_LT(initialised->t_s, 0.0);
  EXPECT_GE(initialised->t_s, -TrackingLoopOptions{}.vio.warmup_s);
  ASSERT_FALSE(recorder.replan_times.empty());
  EXPECT_GE(recorder.replan_times.front(), initialised->t_s);
  ASSERT_TRUE(summary.vio);
  EXPECT_EQ(summary.vio->resets, 0);
  // One pair per tag-camera frame (30 Hz) over the warm-up and the flight, those of the last
  // latency still on their way.
  EXPECT_NEAR(summary.vio->frames, 30.0 * (TrackingLoopOptions{}.vio.warmup_s + kFlight_s), 3.0);
  EXPECT_EQ(summary.collisions, 0);
  // Issue 16's bound for the VIO in the loop: ATE at most 1 % of the path (posyaw-aligned,
  // as `quadtrack eval` computes it); and unaligned, what the controller flew on, within
  // 5 cm over the run (the registration at take-off carries no error to align away).
  EXPECT_GT(summary.vio->path_length, 0.5);
  EXPECT_LE(summary.vio->ate_percent_of_path, 1.0);
  EXPECT_LT(summary.vio->position_error_rmse, 0.05);
  for (const LoopSample& sample : recorder.samples) {
    ASSERT_TRUE(sample.uav_estimate.p_world.allFinite()) << sample.t_s;
  }
}

TEST(VioInTheLoop, ItsThreadChangesNoNumber) {
  const scenario::Scenario s = scenario::loadBuiltinScenario("paper_obstacles");
  TrackingLoopOptions options = vioOptions(kComparedFlight_s);
  // Under the sanitizers a warm-up just long enough for the VIO to initialise (~0.35 s), so
  // that the two runs compare as many estimates in less time.
  if (test::kUnderSanitizer) options.vio.warmup_s = 0.5;
  Recorder threaded_log, inline_log;
  options.vio.threaded = true;
  nlohmann::json threaded = summarise(s, options, &threaded_log).toJson();
  options.vio.threaded = false;
  nlohmann::json inline_run = summarise(s, options, &inline_log).toJson();
  for (nlohmann::json* summary : {&threaded, &inline_run}) {
    (*summary)["planning"].erase("time_ms");
    for (const char* timing : {"time_ms", "front_end_ms", "back_end_ms"}) (*summary)["vio"].erase(timing);
  }
  EXPECT_EQ(threaded.dump(), inline_run.dump());
  ASSERT_EQ(threaded_log.samples.size(), inline_log.samples.size());
  for (std::size_t k = 0; k < threaded_log.samples.size(); ++k) {
    ASSERT_EQ(threaded_log.samples[k].uav_estimate.p_world, inline_log.samples[k].uav_estimate.p_world) << k;
  }
}

// The estimate of the pair exposed at t reaches the loop at the first control step at or
// after t + latency, and never at the step that exposed it (the loop reads the odometry
// before it renders): with a latency of 0, one control period later.
TEST(VioInTheLoop, TheEstimateArrivesAfterItsLatency) {
  const scenario::Scenario s = scenario::loadBuiltinScenario("paper_open_room");
  for (const double latency_s : {0.0, 0.05, 0.12}) {
    TrackingLoopOptions options = vioOptions(0.6);  // it initialises at ~0.35 s
    options.vio.warmup_s = 0.0;  // the loop's clock is then the pairs' clock
    options.vio.latency_s = latency_s;
    Recorder recorder;
    runTrackingLoop(s, options, {&recorder});
    const LoopEvent* initialised = recorder.first("vio_initialised");
    ASSERT_NE(initialised, nullptr) << latency_s;
    const std::string prefix = "tracking since the pair at ";
    ASSERT_EQ(initialised->detail.rfind(prefix, 0), 0U) << initialised->detail;
    const double pair_s = std::stod(initialised->detail.substr(prefix.size()));
    const double control_period_s = 1.0 / options.control_rate_hz;
    EXPECT_GE(initialised->t_s, pair_s + std::max(latency_s, control_period_s) - 1e-9) << latency_s;
    EXPECT_LE(initialised->t_s, pair_s + latency_s + control_period_s + 1e-9) << latency_s;
  }
}

// Without the warm-up the UAV would hold at its start for the VIO's first second while the
// 2 m/s target drives off, and lose it (issue 16's seed study: 3.9 m of mean error).
TEST(VioInTheLoop, TheWarmUpLetsTheVioTrackBeforeTheTargetMoves) {
  const scenario::Scenario s = scenario::loadBuiltinScenario("obstacle_course_2ms");
  Recorder recorder;
  const RunSummary summary = summarise(s, vioOptions(test::kUnderSanitizer ? 1.5 : 3.0), &recorder);
  const LoopEvent* initialised = recorder.first("vio_initialised");
  ASSERT_NE(initialised, nullptr);
  EXPECT_LT(initialised->t_s, 0.0);
  for (const LoopEvent& event : recorder.events) {
    EXPECT_NE(event.kind, "target_lost") << event.t_s;
    if (event.kind == "odometry_hold") {
      EXPECT_LT(event.t_s, 0.0);
    }
  }
  ASSERT_FALSE(recorder.samples.empty());
  EXPECT_DOUBLE_EQ(recorder.samples.front().t_s, 0.0);  // the warm-up is not recorded
  EXPECT_EQ(summary.vio->resets, 0);
}

// An odometry that is the truth but lost for a while, as a VIO whose tracking fails.
class LostForAWhile final : public Odometry {
 public:
  LostForAWhile(double lost_from_s, double lost_until_s) : from_s_(lost_from_s), until_s_(lost_until_s) {}
  void advance(std::int64_t t_ns, const sim::QuadrotorState& truth) override {
    truth_.advance(t_ns, truth);
    const double t_s = static_cast<double>(t_ns) * 1e-9;
    status_ = t_s >= from_s_ && t_s < until_s_ ? OdometryStatus::kLost : OdometryStatus::kTracking;
  }
  control::VehicleState estimate() const override { return truth_.estimate(); }
  OdometryStatus status() const override { return status_; }

 private:
  double from_s_, until_s_;
  TruthOdometry truth_;
  OdometryStatus status_ = OdometryStatus::kTracking;
};

TEST(VioInTheLoop, TheLoopHoldsWhileTheOdometryIsLost) {
  const scenario::Scenario s = scenario::loadBuiltinScenario("paper_open_room");
  TrackingLoopOptions options = vioOptions(6.0);
  Recorder recorder;
  const LoopOutcome outcome =
      runTrackingLoop(s, options, {&recorder}, nullptr, std::make_unique<LostForAWhile>(3.0, 4.5));
  ASSERT_FALSE(outcome.diverged);
  const LoopEvent* hold = recorder.first("odometry_hold");
  ASSERT_NE(hold, nullptr);
  EXPECT_DOUBLE_EQ(hold->t_s, 3.0);
  // No replan while lost; replanning again once it tracks.
  for (const double t_s : recorder.replan_times) EXPECT_FALSE(t_s > 3.0 - 1e-9 && t_s < 4.5 - 1e-9) << t_s;
  ASSERT_FALSE(recorder.replan_times.empty());
  EXPECT_GE(recorder.replan_times.back(), 4.5);
  // Held: from 0.5 s after the loss (the braking from up to the speed limit takes
  // v²/2a ≈ 0.1 m at the scenario's limits) the UAV stays within 0.2 m of where it was then.
  std::optional<Eigen::Vector3d> held_at;
  for (const LoopSample& sample : recorder.samples) {
    if (sample.t_s < 3.5 || sample.t_s >= 4.5) continue;
    EXPECT_EQ(sample.odometry_status, OdometryStatus::kLost);
    if (!held_at) held_at = sample.uav_truth.p_world;
    EXPECT_LT((sample.uav_truth.p_world - *held_at).norm(), 0.2) << sample.t_s;
  }
  EXPECT_TRUE(held_at.has_value());
}

// The truth, logging the sensor stamps the loop feeds it.
class SensorLog final : public Odometry {
 public:
  void advance(std::int64_t t_ns, const sim::QuadrotorState& truth) override { truth_.advance(t_ns, truth); }
  control::VehicleState estimate() const override { return truth_.estimate(); }
  bool usesSensors() const override { return true; }
  void addImu(const common::ImuSample& sample) override { imu_ns->push_back(sample.t_ns); }
  void addStereoPair(std::int64_t t_ns, common::GrayImage /*left*/, common::GrayImage /*right*/) override {
    pair_ns->push_back(t_ns);
  }
  std::vector<std::int64_t>* imu_ns = nullptr;
  std::vector<std::int64_t>* pair_ns = nullptr;

 private:
  TruthOdometry truth_;
};

// The stereo pairs reach the odometry stamped as the cameras stamp them, time_offset late
// on the IMU's clock (whose ticks stay on the 200 Hz grid from the warm-up's start).
TEST(VioInTheLoop, PairsAreStampedWithTheCamerasTimeOffset) {
  const std::string text =
      common::readFile(std::string(QUADTRACK_SOURCE_DIR) + "/scenarios/paper_open_room.yaml", 1 << 20) +
      "simulation:\n  cameras: {time_offset: 0.007}\n";
  const scenario::Scenario s = scenario::parseScenario(text, "offset.yaml");
  TrackingLoopOptions options = vioOptions(0.2);
  options.vio.warmup_s = 0.1;
  std::vector<std::int64_t> imu_ns, pair_ns;
  auto log = std::make_unique<SensorLog>();
  log->imu_ns = &imu_ns;
  log->pair_ns = &pair_ns;
  runTrackingLoop(s, options, {}, nullptr, std::move(log));
  ASSERT_GE(pair_ns.size(), 9U);  // 0.3 s at 30 Hz
  ASSERT_GE(imu_ns.size(), 60U);
  EXPECT_EQ(imu_ns.front(), 0);
  for (std::size_t k = 1; k < imu_ns.size(); ++k) ASSERT_EQ(imu_ns[k] - imu_ns[k - 1], 5'000'000);
  // The warm-up's pairs at its own 30 Hz grid, then the mission's at its frames (the first
  // control step at or after each, 10 ms apart): every stamp 7 ms after a control step.
  EXPECT_EQ(pair_ns.front(), 7'000'000);
  for (const std::int64_t t : pair_ns) EXPECT_EQ((t - 7'000'000) % 10'000'000, 0) << t;
}

// The offset the VIO is told moves each pair onto the IMU's clock: a pair stamped 10 ms late
// is processed once the IMU reaches its exposure, not its stamp.
TEST(VioOdometry, ATimeOffsetItIsToldMovesThePairsOntoTheImuClock) {
  const scenario::Scenario s = scenario::loadBuiltinScenario("paper_open_room");
  const SensorRig rig = sensorRigFor(s);
  const StereoCameras cameras(s, rig, 1);
  BodyMotion body;
  body.T_world_body.translation() = s.uav.start_position;
  const VioRig vio_rig{eurocCameraOf(rig.stereo[0]), eurocCameraOf(rig.stereo[1]), eurocImuOf(rig.imu)};
  const KnownStart start{0, s.uav.start_position, Eigen::Quaterniond::Identity()};
  const auto framesAfter = [&](double told_offset_s) {
    VioOdometryOptions options = VioOdometryOptions::loopDefaults();
    options.latency_s = 0.0;
    options.threaded = false;
    options.vio.camera_time_offset_s = told_offset_s;
    VioOdometry odometry(options, vio_rig, start, 9.81);
    for (std::int64_t t_ns = 0; t_ns <= 50'000'000; t_ns += 5'000'000) {
      common::ImuSample sample;
      sample.t_ns = t_ns;
      sample.accel_imu = Eigen::Vector3d(0.0, 0.0, 9.81);
      odometry.addImu(sample);
    }
    std::array<common::GrayImage, 2> pair = cameras.take(Eigen::Isometry3d::Identity(), body, 0);
    odometry.addStereoPair(60'000'000, std::move(pair[0]), std::move(pair[1]));  // exposed at 50 ms
    odometry.advance(60'000'000, sim::QuadrotorState{});
    return odometry.report().frames;
  };
  EXPECT_EQ(framesAfter(0.01), 1);
  EXPECT_EQ(framesAfter(0.0), 0);  // untold: it still waits for the IMU to reach 60 ms
}

}  // namespace
}  // namespace quadtrack::system
