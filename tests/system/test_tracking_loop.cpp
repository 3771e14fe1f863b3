// The closed loop on the paper's scenarios, shortened: what a run must never do (collide,
// leave the limits, produce NaN) and what it must achieve (the tracking error of issue 6,
// losing the target behind the wall and regaining it), plus determinism and the recorder,
// and the tracking core driven without the simulator, as a vehicle's node drives it.

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/rotation.hpp"
#include "scenario/scenario.hpp"
#include "system/run_metrics.hpp"
#include "system/run_recorder.hpp"
#include "system/sim_setup.hpp"
#include "system/tracking_core.hpp"
#include "system/tracking_loop.hpp"
#include "vio/trajectory_evaluation.hpp"
#include "support/sanitizer.hpp"

namespace quadtrack::system {
namespace {

// Under AddressSanitizer everything runs ~10× slower: the rendered-tag run is shortened to
// 4 s (the target is acquired at ~3.1 s) and the long obstacle run uses truth measurements
// (the tag path is covered by the open-room run).
constexpr bool kSanitized = test::kUnderSanitizer;

// Records the events and the largest planned (setpoint) velocity and acceleration.
struct EventLog : LoopObserver {
  void onSample(const LoopSample& sample) override {
    ASSERT_TRUE(sample.uav_truth.p_world.allFinite()) << "at t = " << sample.t_s;
    ++samples;
    setpoint_z.emplace_back(sample.t_s, sample.setpoint.p_world.z());
  }
  // The highest setpoint from t0 to t1, m.
  double highestSetpoint(double t0, double t1) const {
    double highest = -INFINITY;
    for (const auto& [t, z] : setpoint_z) {
      if (t >= t0 && t <= t1) highest = std::max(highest, z);
    }
    return highest;
  }
  void onEvent(const LoopEvent& event) override { events.push_back(event); }
  void onReplan(const ReplanRecord&) override {}
  bool has(const std::string& kind) const {
    for (const LoopEvent& event : events) {
      if (event.kind == kind) return true;
    }
    return false;
  }
  // The first event of the kind after t_s (or -1).
  double firstTimeAfter(const std::string& kind, double t_s) const {
    for (const LoopEvent& event : events) {
      if (event.kind == kind && event.t_s > t_s) return event.t_s;
    }
    return -1.0;
  }
  double firstTime(const std::string& kind) const { return firstTimeAfter(kind, -INFINITY); }
  std::vector<LoopEvent> events;
  std::vector<std::pair<double, double>> setpoint_z;  ///< (t, setpoint z)
  long samples = 0;
};

// The loop on the simulator's truth: the tests of tracking and planning (the VIO in the
// loop has its own below).
TrackingLoopOptions truthOdometry() {
  TrackingLoopOptions options;
  options.odometry = OdometrySource::kTruth;
  return options;
}

RunSummary runFor(const scenario::Scenario& s, TrackingLoopOptions options, EventLog& log) {
  RunMetrics metrics(s.name, s.seed);
  const LoopOutcome outcome = runTrackingLoop(s, options, {&metrics, &log});
  EXPECT_FALSE(outcome.diverged);
  return metrics.summary(outcome.sim_time_s, 0.0, outcome.interrupted);
}

// Planned setpoints within the per-axis limits of eq. (18) (the QP's hull bounds make them
// hold exactly; 1e-6 covers the rounding of the Bézier evaluation).
void expectWithinLimits(const RunSummary& summary, const scenario::Scenario& s) {
  EXPECT_LE(summary.max_setpoint_velocity_axis, s.uav.max_velocity + 1e-6);
  EXPECT_LE(summary.max_setpoint_acceleration_axis, s.uav.max_acceleration + 1e-6);
}

// No collision, clearance left to every obstacle, and the limits kept.
void expectSafe(const RunSummary& summary, const scenario::Scenario& s) {
  EXPECT_EQ(summary.collisions, 0);
  EXPECT_GT(summary.min_clearance, 0.0);
  expectWithinLimits(summary, s);
}

TEST(TrackingLoop, OpenRoomTracksTheTagWithinThePapersBound) {
  const scenario::Scenario s = scenario::loadBuiltinScenario("paper_open_room");
  TrackingLoopOptions options = truthOdometry();
  options.duration_s = kSanitized ? 4.0 : 20.0;
  EventLog log;
  const RunSummary summary = runFor(s, options, log);
  EXPECT_EQ(log.samples, static_cast<long>(options.duration_s * options.control_rate_hz) + 1);
  EXPECT_EQ(summary.collisions, 0);
  expectWithinLimits(summary, s);
  ASSERT_TRUE(log.has("target_acquired"));
  // The UAV starts 1.4 m from the UGV, outside the camera's view: the search along the
  // nominal route finds it within the first seconds.
  EXPECT_LT(log.firstTime("target_acquired"), 5.0);
  // Issue 6: mean horizontal error at most 0.3 m on this scenario (the full 40 s run
  // measures 0.14 m; the initial 1.4 m approach weighs more in a shorter run).
  if (!kSanitized) {
    EXPECT_LE(summary.tracking_error_mean, 0.3);
    EXPECT_GT(summary.target_visible_fraction, 0.7);
  }
  EXPECT_LT(summary.target_estimate_error_rms, 0.05);
}

// The wall's loss: when the target was lost behind it and when the UAV regained it beyond.
struct WallLoss {
  double lost = 0.0;
  double regained = 0.0;
};

WallLoss flyPastTheWall(const scenario::Scenario& s, EventLog& log) {
  TrackingLoopOptions options = truthOdometry();
  options.duration_s = 26.0;  // the UGV passes the hole at ~15 s; the UAV regains it at ~18-19 s
  if (kSanitized) options.target = TargetSource::kTruth;
  const RunSummary summary = runFor(s, options, log);
  expectSafe(summary, s);
  WallLoss loss;
  loss.lost = log.firstTime("target_lost");
  loss.regained = log.firstTimeAfter("target_regained", loss.lost);
  // The wall hides the target: lost, then regained on the other side.
  EXPECT_GT(loss.lost, 10.0) << "lost too early (or never)";
  EXPECT_GT(loss.regained, loss.lost);
  return loss;
}

TEST(TrackingLoop, ObstaclesGoesAroundTheWallAndRegainsTheTarget) {
  const scenario::Scenario s = scenario::loadBuiltinScenario("paper_obstacles");
  EventLog log;
  const WallLoss loss = flyPastTheWall(s, log);
  // While lost the UAV climbs (loop.lost_climb, 0.6 m, which the 2.5 m room leaves above the
  // 1 m tracking height): its plans end that much higher, so over a loss longer than the
  // 1.5 s lost horizon the setpoint rises by at least half of it.
  const double climb_started = log.firstTime("search_climb");
  EXPECT_GE(climb_started, loss.lost);
  const double tracking_z = s.world.bounds.min.z() + s.target.height + s.tracking.offset.z();
  const double lost_climb_m = TrackingLoopOptions{}.lost_climb_m;
  EXPECT_GE(log.highestSetpoint(loss.lost, loss.regained), tracking_z + 0.5 * lost_climb_m);
  // The comparison below is behaviour, which the Release tree covers; the sanitizers have
  // seen this code run above.
  if (kSanitized) return;
  // Planned over the tracking horizon (3 s) while lost, as before planner.lost_horizon, the
  // UAV approaches the far side ever slower (each plan meets the goal 3 s later) and regains
  // the target later: lost for 3.10 s against 3.43 s (seed 1; with truth measurements 2.90
  // against 3.40 s). Later by at least a replan period (0.1 s), less than which the replans'
  // phase alone could make.
  scenario::Scenario three_seconds = s;
  three_seconds.planner.lost_horizon = 3.0;
  EventLog log_three_seconds;
  const WallLoss slower = flyPastTheWall(three_seconds, log_three_seconds);
  const double replan_period_s = 1.0 / TrackingLoopOptions{}.replan_rate_hz;
  EXPECT_GT(slower.regained - slower.lost, loss.regained - loss.lost + replan_period_s);
}

// A loss the prediction cannot bridge (the hold 1 s after it, well before the UGV is out
// of the hole): the UAV holds, sweeps its spiral around the hold point, and the sweep, not
// the route search, finds the target on the wall's far side, without touching the wall.
TEST(TrackingLoop, ObstaclesSweepFindsTheTargetAfterAnEarlyHold) {
  const scenario::Scenario s = scenario::loadBuiltinScenario("paper_obstacles");
  TrackingLoopOptions options = truthOdometry();
  options.duration_s = 26.0;  // lost at ~15.1 s, found by the sweep at 23.2 s (truth measurements: 21.5 s)
  options.hold_after_s = 1.0;
  options.sweep_after_hold_s = 0.5;
  options.search_after_hold_s = 12.0;
  if (kSanitized) options.target = TargetSource::kTruth;
  EventLog log;
  const RunSummary summary = runFor(s, options, log);
  expectSafe(summary, s);
  const double lost = log.firstTime("target_lost");
  ASSERT_GT(lost, 10.0);
  const double held = log.firstTime("hold");
  const double swept = log.firstTime("sweep");
  EXPECT_NEAR(held, lost - options.lost_after_s + options.hold_after_s, 0.05);
  EXPECT_NEAR(swept, held + options.sweep_after_hold_s, 0.05);
  const double regained = log.firstTimeAfter("target_regained", swept);
  EXPECT_GT(regained, swept);
  EXPECT_LT(regained, options.duration_s);
  EXPECT_LT(log.firstTime("search"), lost);  // only the search before the first detection
}

// Issue 6's faster targets, the whole course with truth measurements through the camera's
// field of view (the tag path is covered above; with tags the means are the same, 0.10 m
// and 0.25 m on seed 1). Bounds of the issue: mean ≤ 0.5 m at 1 m/s, ≤ 0.8 m at 2 m/s; the
// target never leaves the view through the acceleration, the wall's ends and the stop.
void expectFollowsTheCourse(const std::string& name, double mean_error_bound_m) {
  const scenario::Scenario s = scenario::loadBuiltinScenario(name);
  TrackingLoopOptions options = truthOdometry();
  options.target = TargetSource::kTruth;
  EventLog log;
  const RunSummary summary = runFor(s, options, log);
  expectSafe(summary, s);
  EXPECT_LE(summary.tracking_error_mean, mean_error_bound_m);
  EXPECT_FALSE(log.has("target_lost"));
}

TEST(TrackingLoop, FollowsATargetAtOneMetrePerSecondThroughTheCourse) {
  expectFollowsTheCourse("obstacle_course_1ms", 0.5);
}

TEST(TrackingLoop, FollowsATargetAtTwoMetresPerSecondThroughTheCourse) {
  expectFollowsTheCourse("obstacle_course_2ms", 0.8);
}

// `--odometry-noise`: the controller's state is the truth plus white noise of the given
// σ per axis (and exactly the truth without it), and the loop still flies safely on it.
struct OdometryError : LoopObserver {
  void onSample(const LoopSample& sample) override {
    const Eigen::Vector3d error = sample.uav_estimate.p_world - sample.uav_truth.p_world;
    sum_squares += error.squaredNorm();
    largest = std::max(largest, error.cwiseAbs().maxCoeff());
    ++samples;
  }
  void onEvent(const LoopEvent&) override {}
  void onReplan(const ReplanRecord&) override {}
  double rmsPerAxis() const { return std::sqrt(sum_squares / (3.0 * static_cast<double>(samples))); }
  double sum_squares = 0.0;
  double largest = 0.0;
  long samples = 0;
};

TEST(TrackingLoop, OdometryNoiseIsWhatWasAskedFor) {
  const scenario::Scenario s = scenario::loadBuiltinScenario("paper_open_room");
  TrackingLoopOptions options = truthOdometry();
  options.duration_s = 10.0;
  options.target = TargetSource::kTruth;
  OdometryError exact;
  runTrackingLoop(s, options, {&exact});
  EXPECT_EQ(exact.largest, 0.0);

  options.odometry_position_noise_m = 0.05;
  OdometryError noisy;
  RunMetrics metrics(s.name, s.seed);
  const LoopOutcome outcome = runTrackingLoop(s, options, {&noisy, &metrics});
  ASSERT_FALSE(outcome.diverged);
  // 3003 draws: the sample σ is within 5 % of 0.05 m with probability > 0.99.
  EXPECT_NEAR(noisy.rmsPerAxis(), 0.05, 0.0025);
  EXPECT_EQ(metrics.summary(outcome.sim_time_s, 0.0, false).collisions, 0);

  options.odometry_drift_m_per_sqrt_s = -0.1;
  std::string error;
  EXPECT_FALSE(options.isValid(&error));
  EXPECT_NE(error.find("odometry"), std::string::npos);
}

TEST(TrackingLoop, SameSeedSameNumbers) {
  const scenario::Scenario s = scenario::loadBuiltinScenario("paper_obstacles");
  TrackingLoopOptions options = truthOdometry();
  options.duration_s = 4.0;
  options.target = TargetSource::kTruth;
  EventLog first_log;
  EventLog second_log;
  nlohmann::json first = runFor(s, options, first_log).toJson();
  nlohmann::json second = runFor(s, options, second_log).toJson();
  // Everything but what the wall clock measures.
  for (nlohmann::json* summary : {&first, &second}) {
    summary->erase("wall_time_s");
    summary->erase("real_time_factor");
    (*summary)["planning"].erase("time_ms");
  }
  EXPECT_EQ(first.dump(), second.dump());
}

TEST(TrackingLoop, StopFlagEndsTheRunEarly) {
  const scenario::Scenario s = scenario::loadBuiltinScenario("paper_open_room");
  TrackingLoopOptions options = truthOdometry();
  options.duration_s = 10.0;
  options.target = TargetSource::kTruth;
  std::atomic<bool> stop{true};
  EventLog log;
  const LoopOutcome outcome = runTrackingLoop(s, options, {&log}, &stop);
  EXPECT_TRUE(outcome.interrupted);
  EXPECT_EQ(log.samples, 0);
  EXPECT_TRUE(log.has("interrupted"));
}

TEST(TrackingLoop, RejectsBadOptions) {
  const scenario::Scenario s = scenario::loadBuiltinScenario("paper_open_room");
  TrackingLoopOptions options;
  options.control_rate_hz = 50.0;  // below the 100 Hz
  EXPECT_THROW(runTrackingLoop(s, options, {}), std::exception);
  options = {};
  options.inner_loop_rate_hz = 333.0;  // the control period is no multiple of it
  std::string error;
  EXPECT_FALSE(options.isValid(&error));
  EXPECT_NE(error.find("multiple"), std::string::npos) << error;
  EXPECT_EQ(parseTargetSource("tag"), TargetSource::kTag);
  EXPECT_EQ(parseTargetSource("vio"), std::nullopt);
  EXPECT_EQ(parseOdometrySource("vio"), OdometrySource::kVio);
  EXPECT_EQ(parseOdometrySource("truth"), OdometrySource::kTruth);
  EXPECT_EQ(parseOdometrySource("tag"), std::nullopt);
  options = {};
  options.vio.latency_s = -0.01;
  EXPECT_FALSE(options.isValid(&error));
  EXPECT_NE(error.find("latency"), std::string::npos) << error;
}

// The core on its own: measurements of a target standing still beside the hovering UAV, no
// simulator. It acquires the target, plans to above it (plus the offset) and yaws at it.
TEST(TrackingCore, TracksATargetStandingStillWithoutTheSimulator) {
  const scenario::Scenario s = scenario::loadBuiltinScenario("paper_open_room");
  EventLog log;
  TrackingCore core(s, truthOdometry(), {&log}, std::make_unique<TruthOdometry>(), sensorRigFor(s).tag_camera);
  sim::QuadrotorState hover;
  hover.p_world = s.uav.start_position;
  hover.q_world_body = common::yawQuaternion(s.uav.start_yaw);
  const Eigen::Vector3d z(s.uav.start_position.x() + 1.0, s.uav.start_position.y() + 0.3, 0.0);
  constexpr std::int64_t kControlNs = 10'000'000;
  core.start(0);
  ControlStep step;
  for (std::int64_t t_ns = 0; t_ns <= 3'000'000'000; t_ns += kControlNs) {
    core.advanceOdometry(t_ns, t_ns, hover);
    if (t_ns % (3 * kControlNs) == 0) core.observeTargetMeasurement(t_ns, z);
    if (t_ns % (10 * kControlNs) == 0) core.replan(t_ns);
    step = core.control(t_ns);
  }
  ASSERT_TRUE(log.has("search"));
  ASSERT_TRUE(log.has("target_acquired"));
  EXPECT_EQ(core.pursuitMode(), PursuitMode::kTrack);
  EXPECT_TRUE(core.targetVisible());
  ASSERT_TRUE(core.targetEstimate().has_value());
  EXPECT_LT((core.targetEstimate()->head<2>() - z.head<2>()).norm(), 0.01);
  ASSERT_TRUE(core.trajectory().has_value());
  const Eigen::Vector3d end_world = core.trajectory()->evaluate(core.trajectory()->endTime());
  const Eigen::Vector2d above_xy = z.head<2>() + core.trackingOffset().head<2>();
  EXPECT_LT((end_world.head<2>() - above_xy).norm(), 0.15);
  EXPECT_NEAR(step.reference.yaw_rad, std::atan2(0.3, 1.0), 0.05);
  EXPECT_EQ(core.odometry().status(), OdometryStatus::kTracking);
}

TEST(RunRecorder, WritesEveryLineAsItGoes) {
  const std::filesystem::path folder = std::filesystem::temp_directory_path() / "quadtrack_recorder_test";
  std::filesystem::remove_all(folder);
  const scenario::Scenario s = scenario::loadBuiltinScenario("paper_open_room");
  TrackingLoopOptions options = truthOdometry();  // on the VIO, planning starts once it tracks
  options.duration_s = 1.0;
  options.target = TargetSource::kTruth;
  {
    RunRecorder recorder(folder.string(), 0.2);
    runTrackingLoop(s, options, {&recorder});
  }
  auto lines = [&](const std::string& name) {
    std::ifstream in(folder / name);
    long count = 0;
    for (std::string line; std::getline(in, line);) ++count;
    return count;
  };
  EXPECT_EQ(lines("timeseries.csv"), 1 + 101);  // header + 100 Hz over [0, 1] s
  EXPECT_EQ(lines("uav_truth.tum"), 1 + 101);
  EXPECT_EQ(lines("replans.csv"), 1 + 11);  // 10 Hz over [0, 1] s
  EXPECT_EQ(lines("trajectories.jsonl"), 11);
  EXPECT_GE(lines("events.csv"), 2);  // header + the search
  std::filesystem::remove_all(folder);
}

TEST(RunRecorder, QuotesCsvFields) {
  EXPECT_EQ(csvField("plain"), "plain");
  EXPECT_EQ(csvField("a, b"), "\"a, b\"");
  EXPECT_EQ(csvField("say \"hi\""), "\"say \"\"hi\"\"\"");
}

TEST(RunMetrics, QuantilesInterpolate) {
  EXPECT_DOUBLE_EQ(quantile({}, 0.5), 0.0);
  EXPECT_DOUBLE_EQ(quantile({3.0, 1.0, 2.0}, 0.5), 2.0);
  EXPECT_DOUBLE_EQ(quantile({1.0, 2.0, 3.0, 4.0}, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(quantile({1.0, 2.0, 3.0, 4.0}, 1.0), 4.0);
}

TEST(RunMetrics, SummaryHasTheDesignKeys) {
  RunMetrics metrics("x", 7);
  LoopSample sample;
  sample.tracking_error_xy_m = 0.3;
  sample.clearance_m = 0.5;
  metrics.onSample(sample);
  sample.tracking_error_xy_m = 0.4;
  sample.collision = true;
  sample.clearance_m = -0.1;
  metrics.onSample(sample);
  const nlohmann::json j = metrics.summary(1.0, 0.5, false).toJson();
  EXPECT_NEAR(j["tracking_error_xy"]["mean"].get<double>(), 0.35, 1e-12);
  EXPECT_NEAR(j["tracking_error_xy"]["rms"].get<double>(), std::sqrt((0.09 + 0.16) / 2), 1e-12);
  EXPECT_DOUBLE_EQ(j["tracking_error_xy"]["max"].get<double>(), 0.4);
  EXPECT_EQ(j["collisions"].get<int>(), 1);
  EXPECT_DOUBLE_EQ(j["min_clearance"].get<double>(), -0.1);
  for (const char* key : {"max_velocity_axis", "max_acceleration_axis", "sim_time_s", "wall_time_s", "scenario", "seed",
                          "quadtrack_version"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_TRUE(j["planning"]["time_ms"].contains("p99"));
  EXPECT_TRUE(j["target"]["estimate_error_xy"].contains("rms"));
  EXPECT_TRUE(j["target"].contains("visible_fraction"));
}

// Seen at 0 and 0.3 s, unseen from 0.1 to 0.2 (0.2 s to the next sighting), then unseen from
// 0.4 s to the end at 1.0 s: the open stretch, 0.6 s, is the longest.
TEST(RunMetrics, LongestUnseenCountsToTheNextSightingOrTheEnd) {
  RunMetrics metrics("x", 7);
  const auto feed = [&](double t_s, bool visible) {
    LoopSample sample;
    sample.t_s = t_s;
    sample.target_visible = visible;
    metrics.onSample(sample);
  };
  feed(0.0, true);
  feed(0.1, false);
  feed(0.2, false);
  feed(0.3, true);
  EXPECT_NEAR(metrics.summary(0.3, 0.1, false).target_longest_unseen_s, 0.2, 1e-12);
  feed(0.4, false);
  feed(0.5, false);
  EXPECT_NEAR(metrics.summary(1.0, 0.1, false).target_longest_unseen_s, 0.6, 1e-12);
  EXPECT_NEAR(metrics.summary(1.0, 0.1, false).toJson()["target"]["longest_unseen_s"].get<double>(), 0.6, 1e-12);
}

// Ten minutes at 100 Hz, 60001 control steps, past the RunMetrics::kMaxOdometryPoses it holds
// for the aligned ATE: a circle of 2 m radius at 0.5 rad/s, flown on an estimate rotated by
// 0.3 rad of yaw, shifted, off by a wobble of 5 cm per axis and drifting 0.2 mm/s.
// - The poses held stay within the bound (every second step, stride 2).
// - The ATE and the rotation error left by the aligning yaw, from that subsample, are the
//   full evaluation's to 1e-4: subsampling smooth errors every h = 0.02 s over T = 600 s
//   changes their mean squares by about h/T = 3e-5 (a Riemann sum's error).
// - The counted figures are exact: the path (the same sum as the full evaluation's, in the
//   same order), the tracked fraction with a 10 s loss, the unaligned error, the final drift.
TEST(RunMetrics, ATenMinuteRunsVioFiguresComeFromBoundedMemory) {
  RunMetrics metrics("x", 7);
  metrics.setVioReport(VioReport{});
  const Eigen::Quaterniond q_yaw(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()));
  const Eigen::Vector3d shift(1.0, -2.0, 0.5);
  std::vector<vio::StampedPose> all_estimate, all_truth;
  double square_sum = 0.0;
  double last_error_m = 0.0;
  const int steps = 60001;
  for (int k = 0; k < steps; ++k) {
    const double t_s = 0.01 * k;
    LoopSample sample;
    sample.t_s = t_s;
    sample.uav_truth.p_world = Eigen::Vector3d(2.0 * std::cos(0.5 * t_s), 2.0 * std::sin(0.5 * t_s), 1.0);
    const Eigen::Vector3d wobble(std::sin(2.1 * t_s), std::cos(0.7 * t_s), std::sin(1.3 * t_s + 0.4));
    const Eigen::Vector3d drift(2e-4 * t_s, 0.0, 0.0);  // 0.12 m at the end: no alignment takes it out
    sample.uav_estimate.p_world = q_yaw * sample.uav_truth.p_world + shift + 0.05 * wobble + drift;
    sample.uav_estimate.q_world_body = q_yaw;
    const bool tracking = t_s < 100.0 || t_s >= 110.0;
    sample.odometry_status = tracking ? OdometryStatus::kTracking : OdometryStatus::kLost;
    metrics.onSample(sample);
    square_sum += (sample.uav_estimate.p_world - sample.uav_truth.p_world).squaredNorm();
    last_error_m = (sample.uav_estimate.p_world - sample.uav_truth.p_world).norm();
    if (!tracking) continue;
    const auto t_ns = static_cast<std::int64_t>(std::llround(t_s * 1e9));
    all_estimate.push_back({t_ns, sample.uav_estimate.p_world, sample.uav_estimate.q_world_body});
    all_truth.push_back({t_ns, sample.uav_truth.p_world, sample.uav_truth.q_world_body});
  }
  EXPECT_LE(metrics.odometryPosesHeld(), RunMetrics::kMaxOdometryPoses);
  EXPECT_EQ(metrics.odometryPosesHeld(), (all_estimate.size() + 1) / 2);  // 59001 tracked steps, every second
  const vio::TrajectoryEvaluation full = vio::evaluateTrajectory(all_estimate, all_truth);
  ASSERT_TRUE(full.ok()) << full.message;
  EXPECT_GT(full.ate_rmse_m, 0.05);  // the wobble and the drift; the alignment takes out the yaw and the shift
  // The first 32768 tracked steps alone (a buffer that stops when full) miss half the drift.
  const std::vector<vio::StampedPose> first_estimate(all_estimate.begin(), all_estimate.begin() + 32768);
  const std::vector<vio::StampedPose> first_truth(all_truth.begin(), all_truth.begin() + 32768);
  EXPECT_LT(vio::evaluateTrajectory(first_estimate, first_truth).ate_rmse_m, 0.95 * full.ate_rmse_m);

  const RunSummary summary = metrics.summary(600.0, 1.0, false);
  ASSERT_TRUE(summary.vio.has_value());
  const VioSummary& vio = *summary.vio;
  EXPECT_NEAR(vio.ate_rmse, full.ate_rmse_m, 1e-4 * full.ate_rmse_m);
  EXPECT_NEAR(vio.rotation_rmse_deg, full.rotation_rmse_deg, 1e-4 * full.rotation_rmse_deg);
  EXPECT_EQ(vio.path_length, full.path_length_m);
  // 1 m/s along the arcs before and after the loss, and the chord across it (5.005 rad); the
  // chords of 0.005 rad between steps are 1e-6 shorter than the arcs.
  EXPECT_NEAR(vio.path_length, 99.99 + 490.0 + 4.0 * std::sin(2.5025), 1e-3);
  EXPECT_NEAR(vio.ate_percent_of_path, 100.0 * vio.ate_rmse / vio.path_length, 1e-12);
  EXPECT_NEAR(vio.tracking_fraction, 1.0 - 1000.0 / steps, 1e-12);
  EXPECT_NEAR(vio.position_error_rmse, std::sqrt(square_sum / steps), 1e-12);
  EXPECT_EQ(vio.final_drift, last_error_m);
}

}  // namespace
}  // namespace quadtrack::system
