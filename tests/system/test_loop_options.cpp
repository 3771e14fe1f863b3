#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "common/file_io.hpp"
#include "common/input_error.hpp"
#include "scenario/scenario.hpp"
#include "support/scenario_files.hpp"
#include "system/loop_options.hpp"

namespace quadtrack::system {
namespace {

using test::paperObstaclesText;

TEST(LoopOptions, WithoutALoopSectionAreTheDefaults) {
  const scenario::Scenario scenario = scenario::parseScenario(paperObstaclesText(), "test.yaml");
  const TrackingLoopOptions options = loopOptionsFor(scenario);
  const TrackingLoopOptions defaults;
  EXPECT_EQ(options.duration_s, scenario.duration);
  EXPECT_EQ(effectiveOptionsJson(options)["loop"], effectiveOptionsJson(defaults)["loop"]);
  EXPECT_EQ(options.ekf.initialisation, target::EkfInitialisation::kTwoDetections);
  std::string error;
  EXPECT_TRUE(options.isValid(&error)) << error;
}

// The "loop" block of summary.json pasted back into the scenario (JSON is YAML's flow
// style) gives the same options: a run can be repeated from its own output.
TEST(LoopOptions, TheSummarysBlockReadsBackAsTheSameOptions) {
  const std::string text = paperObstaclesText() +
                           "loop: {control_rate: 200, inner_loop_rate: 1000, hold_after: 3, search_yaw_rate: -0.5, lost_climb: 0.3, "
                           "sweep_after_hold: 0, sweep_speed: 0.7, search_after_hold: 6, "
                           "thrust_range: [0.2, 0.8], ekf: {q_a: 0.2, sigma_theta: 0.1}, "
                           "odometry_turn_after: 2, drift_speed: 0.1, drift_acceleration: 0, max_drift_margin: 0.3, "
                           "vio: {latency: 0.08, threaded: false, window_size: 8, max_features: 120, "
                           "max_imu_wait: 0.5, max_estimate_age: 0.4, min_restart_landmarks: 30}}\n";
  const TrackingLoopOptions options = loopOptionsFor(scenario::parseScenario(text, "test.yaml"));
  EXPECT_EQ(options.control_rate_hz, 200.0);
  EXPECT_EQ(options.inner_loop_rate_hz, 1000.0);
  EXPECT_EQ(options.hold_after_s, 3.0);
  EXPECT_EQ(options.search_yaw_rate_rad_s, -0.5);
  EXPECT_EQ(options.lost_climb_m, 0.3);
  EXPECT_EQ(options.sweep_after_hold_s, 0.0);
  EXPECT_EQ(options.sweep_speed_m_s, 0.7);
  EXPECT_EQ(options.search_after_hold_s, 6.0);
  EXPECT_EQ(options.min_thrust_fraction, 0.2);
  EXPECT_EQ(options.max_thrust_fraction, 0.8);
  EXPECT_EQ(options.ekf.process_noise.q_a, 0.2);
  EXPECT_EQ(options.ekf.sigma_theta, 0.1);
  EXPECT_EQ(options.ekf.sigma_px, TrackingLoopOptions{}.ekf.sigma_px);  // untouched keys keep their defaults
  EXPECT_EQ(options.vio.latency_s, 0.08);
  EXPECT_FALSE(options.vio.threaded);
  EXPECT_EQ(options.vio.vio.estimator.window_size, 8);
  EXPECT_EQ(options.vio.vio.tracker.max_features, 120);
  EXPECT_EQ(options.vio.vio.estimator.max_iterations, TrackingLoopOptions{}.vio.vio.estimator.max_iterations);
  EXPECT_EQ(options.odometry_turn_after_s, 2.0);
  EXPECT_EQ(options.drift_speed_m_s, 0.1);
  EXPECT_EQ(options.drift_acceleration_m_s2, 0.0);
  EXPECT_EQ(options.max_drift_margin_m, 0.3);
  EXPECT_EQ(options.vio.max_imu_wait_s, 0.5);
  EXPECT_EQ(options.vio.max_estimate_age_s, 0.4);
  EXPECT_EQ(options.vio.vio.estimator.min_restart_landmarks, 30);
  std::string error;
  EXPECT_TRUE(options.isValid(&error)) << error;

  const nlohmann::json block = effectiveOptionsJson(options)["loop"];
  const TrackingLoopOptions again =
      loopOptionsFor(scenario::parseScenario(paperObstaclesText() + "loop: " + block.dump() + "\n", "again.yaml"));
  EXPECT_EQ(effectiveOptionsJson(again)["loop"], block);
}

TEST(LoopOptions, CombinationsTheSectionCannotCheckFailValidation) {
  std::string error;
  // Each key is in range, but the control period is not a multiple of the inner loop's.
  TrackingLoopOptions options = loopOptionsFor(scenario::parseScenario(
      paperObstaclesText() + "loop: {control_rate: 300, inner_loop_rate: 400}\n", "test.yaml"));
  EXPECT_FALSE(options.isValid(&error));
  EXPECT_NE(error.find("multiple"), std::string::npos) << error;
  // An estimate counted stale before it can have arrived, and a restart that needs more
  // features than the tracker keeps.
  options = loopOptionsFor(
      scenario::parseScenario(paperObstaclesText() + "loop: {vio: {latency: 0.1, max_estimate_age: 0.1}}\n", "t"));
  EXPECT_FALSE(options.isValid(&error));
  EXPECT_NE(error.find("max_estimate_age"), std::string::npos) << error;
  options = loopOptionsFor(
      scenario::parseScenario(paperObstaclesText() + "loop: {vio: {max_features: 50, min_restart_landmarks: 60}}\n", "t"));
  EXPECT_FALSE(options.isValid(&error));
  EXPECT_NE(error.find("min_restart_landmarks"), std::string::npos) << error;
  // Hold before lost.
  options = loopOptionsFor(scenario::parseScenario(paperObstaclesText() + "loop: {lost_after: 2, hold_after: 1}\n", "t"));
  EXPECT_FALSE(options.isValid(&error));
  EXPECT_NE(error.find("lost_after_s <= hold_after_s"), std::string::npos) << error;
  // The section refuses a negative sweep time or a sweep speed that is not positive.
  for (const std::string bad : {"sweep_after_hold: -1", "sweep_speed: 0", "odometry_turn_after: -1", "max_drift_margin: -0.1"}) {
    try {
      scenario::parseScenario(paperObstaclesText() + "loop: {" + bad + "}\n", "test.yaml");
      ADD_FAILURE() << "accepted " << bad;
    } catch (const common::InputError& error) {
      EXPECT_NE(std::string(error.what()).find(bad.substr(0, bad.find(':'))), std::string::npos) << error.what();
    }
  }
}

TEST(LoopOptions, TheVioSubsectionNamesTheKeyItRefuses) {
  const std::string base = paperObstaclesText();
  for (const std::string bad : {"latency: 2", "window_size: 1", "lag: 0.1", "max_imu_wait: -0.1", "max_estimate_age: 0",
                                "min_restart_landmarks: -1"}) {
    try {
      scenario::parseScenario(base + "loop: {vio: {" + bad + "}}\n", "test.yaml");
      ADD_FAILURE() << "accepted " << bad;
    } catch (const common::InputError& error) {
      EXPECT_NE(std::string(error.what()).find("loop.vio"), std::string::npos) << error.what();
    }
  }
}

// The durations' ranges as the message says them: zero allowed or not.
TEST(LoopOptions, TheVioDurationsSayTheirRange) {
  const std::string base = paperObstaclesText();
  for (const auto& [bad, range] : std::vector<std::pair<std::string, std::string>>{
           {"latency: 1.5", "expected a latency in [0, 1] s"},
           {"warmup: -1", "expected a warm-up in [0, 10] s"},
           {"max_imu_wait: 11", "expected a wait in [0, 10] s"},
           {"max_estimate_age: 0", "expected an age in (0, 10] s"}}) {
    try {
      scenario::parseScenario(base + "loop: {vio: {" + bad + "}}\n", "test.yaml");
      ADD_FAILURE() << "accepted " << bad;
    } catch (const common::InputError& error) {
      EXPECT_NE(std::string(error.what()).find(range), std::string::npos) << error.what();
    }
  }
  EXPECT_NO_THROW(scenario::parseScenario(base + "loop: {vio: {latency: 0, warmup: 0, max_imu_wait: 0}}\n", "test.yaml"));
}

TEST(LoopOptions, TheSummaryNamesTheSourcesAndTheirNoise) {
  TrackingLoopOptions options;
  EXPECT_EQ(effectiveOptionsJson(options)["odometry"]["source"], "vio");  // the default
  EXPECT_EQ(effectiveOptionsJson(options)["loop"]["vio"]["latency"], options.vio.latency_s);
  options.target = TargetSource::kTruth;
  options.odometry = OdometrySource::kTruth;
  options.odometry_drift_m_per_sqrt_s = 0.01;
  const nlohmann::json json = effectiveOptionsJson(options);
  EXPECT_EQ(json["target"], "truth");
  EXPECT_EQ(json["odometry"]["source"], "truth");
  EXPECT_EQ(json["odometry"]["drift"], 0.01);
  EXPECT_EQ(json["duration"], options.duration_s);
}

}  // namespace
}  // namespace quadtrack::system
