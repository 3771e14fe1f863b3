// The paper's system as one program: the UAV flies on its own VIO (rendered stereo pair,
// simulated IMU), the estimate reaches the loop after its latency, the numbers do not depend
// on the VIO's thread, and the loop holds while the odometry cannot be flown on.

#include <gtest/gtest.h>

#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "common/angles.hpp"
#include "common/file_io.hpp"
#include "common/rotation.hpp"
#include "scenario/scenario.hpp"
#include "system/planning_map.hpp"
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

// A loss longer than odometry_turn_after_s turns the stereo pair to the map's most open
// view (where a VIO finds landmarks to restart on) and holds it there; when the odometry
// tracks again, the obstacles have grown by the drift the loss may have left.
TEST(VioInTheLoop, ALongLossTurnsTheCamerasToTheOpenRoomAndGrowsTheObstacles) {
  const scenario::Scenario s = scenario::loadBuiltinScenario("paper_obstacles");
  // Lost at 11 s, when the UAV faces the wall 4 m from the start with the target before it.
  constexpr double kLost_s = 11.0, kFound_s = 14.0;
  TrackingLoopOptions options = vioOptions(kFound_s + 1.5);
  Recorder recorder;
  const LoopOutcome outcome =
      runTrackingLoop(s, options, {&recorder}, nullptr, std::make_unique<LostForAWhile>(kLost_s, kFound_s));
  ASSERT_FALSE(outcome.diverged);
  std::optional<LoopSample> at_loss, before_turn, turned;
  for (const LoopSample& sample : recorder.samples) {
    if (!at_loss && sample.t_s >= kLost_s) at_loss = sample;
    if (!before_turn && sample.t_s >= kLost_s + options.odometry_turn_after_s - 0.02) before_turn = sample;
    if (!turned && sample.t_s >= kFound_s - 0.05) turned = sample;
  }
  ASSERT_TRUE(at_loss && before_turn && turned);
  const double yaw_at_loss = common::yawOf(at_loss->uav_truth.q_world_body);
  const double open_yaw = mostOpenYaw(buildPlanningMap(s), at_loss->uav_truth.p_world, yaw_at_loss, 4.0);
  // The hold keeps the heading for its first second, then turns: the PD yaw loop closes a
  // 2.1 rad turn to 1.6 rad in 1 s and to 0.11 rad (5 %) in 2 s; 10 % allowed.
  EXPECT_LT(std::abs(common::wrapAngle(common::yawOf(before_turn->uav_truth.q_world_body) - yaw_at_loss)), 0.1);
  EXPECT_LT(std::abs(common::wrapAngle(common::yawOf(turned->uav_truth.q_world_body) - open_yaw)),
            0.1 * std::abs(common::wrapAngle(open_yaw - yaw_at_loss)))
      << "open view at " << open_yaw << " rad, the UAV faces " << common::yawOf(turned->uav_truth.q_world_body);
  EXPECT_GT(std::abs(common::wrapAngle(open_yaw - yaw_at_loss)), 0.3) << "the test needs a turn to see";
  // 3 s lost: 0.05·3 + 0.1·3²/2 = 0.6 m of drift, at most max_drift_margin_m.
  const LoopEvent* grown = recorder.first("drift_margin");
  ASSERT_NE(grown, nullptr);
  EXPECT_GE(grown->t_s, kFound_s);
  EXPECT_NE(grown->detail.find(fmt::format("by {:.2f} m", options.max_drift_margin_m)), std::string::npos) << grown->detail;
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

// The VIO at rest on the open room's start, fed by hand: the IMU at 200 Hz, the rendered pair
// at 30 Hz where a flag says.
class VioAtRest : public ::testing::Test {
 protected:
  VioAtRest()
      : scenario_(scenario::loadBuiltinScenario("paper_open_room")),
        rig_(sensorRigFor(scenario_)),
        cameras_(scenario_, rig_, 1),
        odometry_(options(), VioRig{eurocCameraOf(rig_.stereo[0]), eurocCameraOf(rig_.stereo[1]), eurocImuOf(rig_.imu)},
                  KnownStart{0, scenario_.uav.start_position, Eigen::Quaterniond::Identity()}, 9.81) {
    body_.T_world_body.translation() = scenario_.uav.start_position;
  }
  static VioOdometryOptions options() {
    VioOdometryOptions options = VioOdometryOptions::loopDefaults();
    options.threaded = false;
    return options;
  }
  // Runs from now_ns_ to until_s, with IMU readings and pairs as told; the events, in order.
  void run(double until_s, bool imu, bool pairs) {
    const std::int64_t until_ns = std::llround(until_s * 1e9);
    for (; now_ns_ <= until_ns; now_ns_ += 5'000'000) {
      if (imu) {
        common::ImuSample sample;
        sample.t_ns = now_ns_;
        sample.accel_imu = Eigen::Vector3d(0.0, 0.0, 9.81);
        odometry_.addImu(sample);
      }
      if (pairs && now_ns_ % 35'000'000 == 0) {
        std::array<common::GrayImage, 2> pair = cameras_.take(Eigen::Isometry3d::Identity(), body_, frame_++);
        odometry_.addStereoPair(now_ns_, std::move(pair[0]), std::move(pair[1]));
      }
      odometry_.advance(now_ns_, sim::QuadrotorState{});
      for (OdometryEvent& event : odometry_.takeEvents()) events_.push_back(std::move(event));
    }
  }
  std::vector<std::string> kindsSince(std::size_t first) const {
    std::vector<std::string> kinds;
    for (std::size_t k = first; k < events_.size(); ++k) kinds.push_back(events_[k].kind);
    return kinds;
  }

  scenario::Scenario scenario_;
  SensorRig rig_;
  StereoCameras cameras_;
  BodyMotion body_;
  VioOdometry odometry_;
  std::int64_t now_ns_ = 0;
  std::uint64_t frame_ = 0;
  std::vector<OdometryEvent> events_;
};

// Through a gap in the IMU's readings the pairs wait for it: the window bridges the gap
// without a reset. The pairs stopping is a loss (vio_stale) after max_estimate_age_s, and
// their return a recovery.
TEST_F(VioAtRest, BridgesAnImuGapAndLosesTrackingWhenThePairsStop) {
  run(1.6, true, true);
  ASSERT_EQ(odometry_.status(), OdometryStatus::kTracking) << "did not initialise at rest";
  const int frames_before_gap = odometry_.report().frames;
  std::size_t first = events_.size();
  run(1.8, false, true);  // 0.2 s without IMU readings: the pairs wait
  EXPECT_LE(odometry_.report().frames, frames_before_gap + 2);  // those in flight at the gap's start
  run(2.2, true, true);
  // The pairs of 1.6-2.2 s (17 at one per 35 ms) less those still in flight (the latency).
  EXPECT_GE(odometry_.report().frames, frames_before_gap + 15);
  EXPECT_EQ(odometry_.report().resets, 0);
  EXPECT_EQ(odometry_.status(), OdometryStatus::kTracking);
  EXPECT_TRUE(kindsSince(first).empty()) << kindsSince(first).front();

  first = events_.size();
  run(2.7, true, false);  // the cameras stop
  EXPECT_EQ(odometry_.status(), OdometryStatus::kLost);
  ASSERT_EQ(kindsSince(first), std::vector<std::string>{"vio_stale"});
  // max_estimate_age_s (0.3 s) after the last pair, at most a pair's period before 2.2 s.
  const double stale_s = 1e-9 * static_cast<double>(events_[first].t_ns);
  EXPECT_GT(stale_s, 2.2 - 0.035 + 0.3);
  EXPECT_LT(stale_s, 2.2 + 0.3 + 0.01);
  first = events_.size();
  run(3.0, true, true);
  EXPECT_EQ(odometry_.status(), OdometryStatus::kTracking);
  EXPECT_EQ(kindsSince(first), std::vector<std::string>{"vio_recovered"});
}

}  // namespace
}  // namespace quadtrack::system
