#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "common/file_io.hpp"
#include "common/input_error.hpp"
#include "scenario/scenario.hpp"
#include "sim/quadrotor.hpp"
#include "support/image_statistics.hpp"
#include "support/scenario_files.hpp"
#include "system/loop_options.hpp"
#include "system/rig_cameras.hpp"
#include "system/sim_setup.hpp"

namespace quadtrack::system {
namespace {

using test::paperObstaclesText;

scenario::Scenario withSimulation(const std::string& section) {
  return scenario::parseScenario(paperObstaclesText() + "simulation:\n" + section, "test.yaml");
}

double baselineOf(const SensorRig& rig) {
  return (rig.stereo[0].T_body_cam.translation() - rig.stereo[1].T_body_cam.translation()).norm();
}

/// The body near the paper scenario's start, looking along +x, with velocities; off the
/// textures' grid lines (y = 0 is one), so that two views 1 µm apart see the same texels.
BodyMotion bodyAtStart(const Eigen::Vector3d& omega_body = Eigen::Vector3d::Zero()) {
  BodyMotion body;
  body.T_world_body.translation() = Eigen::Vector3d(0.1, 0.0137, 1.0137);
  body.omega_body = omega_body;
  return body;
}

// The default rig is the paper's D435i on a quadrotor: the infrared pair at 640 × 480 with
// a 50 mm baseline, a 4 ms exposure, the camera-IMU offset told to the VIO, and the IMU
// shaken by the rotors as EuRoC's is, referred to this quadrotor's hover speed.
TEST(SensorRig, TheDefaultIsAD435iOnAQuadrotor) {
  const scenario::Scenario scenario = scenario::parseScenario(paperObstaclesText(), "test.yaml");
  const SensorRig rig = sensorRigFor(scenario);
  ASSERT_EQ(rig.stereo.size(), 2U);
  EXPECT_EQ(rig.stereo[0].spec.width, 640);
  EXPECT_EQ(rig.stereo[0].spec.intrinsics.fx, 382.0);
  EXPECT_NEAR(baselineOf(rig), 0.05, 1e-15);
  EXPECT_EQ(rig.exposure.exposure_s, 0.004);
  EXPECT_TRUE(rig.exposure.time_offset_told);
  EXPECT_FALSE(rig.exposure.time_offset_estimated);
  EXPECT_EQ(rig.imu.vibration.acceleration_rms, 1.3);
  EXPECT_EQ(rig.imu.vibration.angular_rate_rms, 0.1);
  EXPECT_EQ(rig.imu.vibration.hover_rotor_speed, sim::hoverRotorSpeed(quadrotorFor(scenario)));
}

// Baseline and resolution: the pair is rebuilt with them, and the VIO's cameras follow.
TEST(SensorRig, BaselineAndResolutionKnobs) {
  const SensorRig rig = sensorRigFor(withSimulation("  cameras: {stereo_baseline: 0.1, stereo_resolution: [848, 480]}\n"));
  EXPECT_NEAR(baselineOf(rig), 0.1, 1e-15);
  EXPECT_EQ(rig.stereo[1].spec.width, 848);
  EXPECT_EQ(rig.stereo[1].spec.intrinsics.fx, 427.0);
  EXPECT_EQ(rig.stereo[1].spec.intrinsics.cx, 423.5);
  const vio::EurocCamera right = eurocCameraOf(rig.stereo[1]);
  EXPECT_EQ(right.width, 848);
  EXPECT_TRUE(right.T_body_cam.isApprox(rig.stereo[1].T_body_cam));
  EXPECT_EQ(rig.tag_camera.spec.width, 640);  // the tag camera is not the infrared pair
  EXPECT_THROW(sensorRigFor(withSimulation("  cameras: {exposure: 0.03, rate: 60}\n")), common::InputError);
}

// summary.json's "simulation" block, pasted back as the scenario's section, is the same rig.
TEST(SensorRig, TheSimulationBlockReadsBack) {
  const scenario::Scenario scenario = withSimulation(
      "  imu: {vibration_acceleration: 2.0}\n"
      "  cameras: {exposure: 0.008, time_offset_told: false, time_offset_estimated: true}\n"
      "  scene: {plain: [floor]}\n");
  const nlohmann::json block = simulationOptionsJson(scenario);
  EXPECT_EQ(block["imu"]["vibration_acceleration"], 2.0);
  EXPECT_EQ(block["cameras"]["exposure"], 0.008);
  EXPECT_EQ(block["cameras"]["time_offset_told"], false);
  EXPECT_EQ(block["cameras"]["time_offset_estimated"], true);
  const scenario::Scenario again = scenario::parseScenario(paperObstaclesText() + "simulation: " + block.dump() + "\n", "again.yaml");
  EXPECT_EQ(simulationOptionsJson(again), block);
}

// The calibration's residual errors: the IMU's true axes are off the ideal by draws of the
// scale and misalignment, and the pair as reported to the VIO is off the truth by draws of
// the intrinsics and mounting errors (each within 5 σ; the mounting's rotation, about the
// body origin, also moves each camera by its distance from there times the angle); with the
// errors at zero, the reported rig is the truth and the IMU ideal.
TEST(SensorRig, CalibrationErrorsSeparateTheReportedRigFromTheTruth) {
  const scenario::Scenario scenario = scenario::parseScenario(paperObstaclesText(), "test.yaml");
  const SensorRig truth = sensorRigFor(scenario);
  const SensorRig reported = calibratedRig(truth, scenario.seed);
  const CalibrationError& e = truth.calibration;
  const Eigen::Matrix3d axes_error = truth.imu.accelerometer_sensitivity - Eigen::Matrix3d::Identity();
  EXPECT_GT(axes_error.diagonal().cwiseAbs().maxCoeff(), 0.0);
  EXPECT_LT(axes_error.diagonal().cwiseAbs().maxCoeff(), 5.0 * e.imu_scale);
  EXPECT_LT((axes_error - Eigen::Matrix3d(axes_error.diagonal().asDiagonal())).cwiseAbs().maxCoeff(),
            5.0 * e.imu_misalignment_rad);
  EXPECT_EQ(reported.imu.accelerometer_sensitivity, Eigen::Matrix3d::Identity());
  for (std::size_t k = 0; k < 2; ++k) {
    const double focal_error = reported.stereo[k].spec.intrinsics.fx - truth.stereo[k].spec.intrinsics.fx;
    EXPECT_NE(focal_error, 0.0);
    EXPECT_LT(std::abs(focal_error), 5.0 * e.intrinsics_px);
    const Eigen::Isometry3d T_error = truth.stereo[k].T_body_cam.inverse() * reported.stereo[k].T_body_cam;
    EXPECT_GT(Eigen::AngleAxisd(T_error.linear()).angle(), 0.0);
    EXPECT_LT(Eigen::AngleAxisd(T_error.linear()).angle(), 5.0 * std::sqrt(3.0) * e.extrinsic_rotation_rad);
    EXPECT_LT((reported.stereo[k].T_body_cam.translation() - truth.stereo[k].T_body_cam.translation()).norm(),
              5.0 * std::sqrt(3.0) * (e.extrinsic_translation_m +
                                      truth.stereo[k].T_body_cam.translation().norm() * e.extrinsic_rotation_rad));
  }
  // One error for the rectified pair: their relative pose stays exact.
  const Eigen::Isometry3d truth_left_right = truth.stereo[0].T_body_cam.inverse() * truth.stereo[1].T_body_cam;
  const Eigen::Isometry3d reported_left_right = reported.stereo[0].T_body_cam.inverse() * reported.stereo[1].T_body_cam;
  EXPECT_TRUE(reported_left_right.isApprox(truth_left_right, 1e-12));
  EXPECT_EQ(reported.stereo[0].spec.intrinsics.fx, reported.stereo[1].spec.intrinsics.fx);
  EXPECT_EQ(reported.tag_camera.spec.intrinsics.fx, truth.tag_camera.spec.intrinsics.fx);

  const scenario::Scenario exact = withSimulation(
      "  calibration: {imu_scale: 0, imu_misalignment: 0, intrinsics: 0, extrinsic_rotation: 0, "
      "extrinsic_translation: 0}\n");
  const SensorRig perfect = sensorRigFor(exact);
  EXPECT_EQ(perfect.imu.gyroscope_sensitivity, Eigen::Matrix3d::Identity());
  const SensorRig perfect_reported = calibratedRig(perfect, exact.seed);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(perfect_reported.stereo[k].spec.intrinsics.fx, perfect.stereo[k].spec.intrinsics.fx);
    EXPECT_TRUE(perfect_reported.stereo[k].T_body_cam.isApprox(perfect.stereo[k].T_body_cam, 1e-15));
  }
  EXPECT_THROW(withSimulation("  calibration: {intrinsics: -1}\n"), common::InputError);
}

// The two infrared cameras have noise streams of their own: with the pair 1 µm apart (the
// same view), left − right is the difference of two independent noises, σ√2 (each 2 grey
// levels, plus rounding: √(2 (4 + 1/12)) = 2.86), where a shared stream would give 0.
TEST(StereoCameras, EachCameraHasItsOwnNoise) {
  const scenario::Scenario scenario = withSimulation("  cameras: {stereo_baseline: 0.000001, gain_variation: 0}\n");
  const StereoCameras cameras(scenario, sensorRigFor(scenario), 2);
  const std::array<common::GrayImage, 2> pair = cameras.take(Eigen::Isometry3d::Identity(), bodyAtStart(), 3);
  double sum_sq = 0.0;
  for (std::size_t i = 0; i < pair[0].pixels.size(); ++i) sum_sq += std::pow(pair[0].pixels[i] - pair[1].pixels[i], 2);
  const double difference_std = std::sqrt(sum_sq / static_cast<double>(pair[0].pixels.size()));
  EXPECT_NEAR(difference_std, 2.86, 0.15);
}

// The gain changes from frame to frame, the same for both cameras (one auto-exposure), with
// the standard deviation of its log the option's; each frame's gain depends on its index only.
TEST(StereoCameras, GainChangesBetweenFramesAndIsSharedByThePair) {
  std::vector<double> logs;
  for (std::uint64_t frame = 0; frame < 2000; ++frame) logs.push_back(std::log(frameGainFactor(42, frame, 0.02)));
  double mean = 0.0, sq = 0.0;
  for (const double l : logs) mean += l / logs.size();
  for (const double l : logs) sq += (l - mean) * (l - mean) / logs.size();
  // 2000 draws: the standard deviation within 5 % (its standard error is 1.6 %).
  EXPECT_NEAR(std::sqrt(sq), 0.02, 0.001);
  EXPECT_NEAR(mean, 0.0, 3.0 * 0.02 / std::sqrt(2000.0));
  EXPECT_EQ(frameGainFactor(42, 17, 0.02), frameGainFactor(42, 17, 0.02));
  EXPECT_EQ(frameGainFactor(42, 17, 0.0), 1.0);

  const scenario::Scenario scenario = withSimulation("  cameras: {stereo_baseline: 0.000001, gain_variation: 0.05}\n");
  const StereoCameras cameras(scenario, sensorRigFor(scenario), 2);
  std::vector<double> frame_means;
  for (std::uint64_t frame = 0; frame < 6; ++frame) {
    const std::array<common::GrayImage, 2> pair = cameras.take(Eigen::Isometry3d::Identity(), bodyAtStart(), frame);
    EXPECT_NEAR(test::meanGrey(pair[0]), test::meanGrey(pair[1]), 0.05) << "frame " << frame;  // noise only: 2/√307200 apart
    frame_means.push_back(test::meanGrey(pair[0]));
  }
  const auto [lowest, highest] = std::minmax_element(frame_means.begin(), frame_means.end());
  EXPECT_GT(*highest - *lowest, 1.0);  // 5 % of a ~100 grey-level mean, over six frames
}

// The exposure blurs while the body turns (2 rad/s of yaw over 8 ms: 6 px at 382 px), and
// not at rest or with the shutter open for no time.
TEST(CameraSensor, ExposureBlursWhileTheBodyTurns) {
  const scenario::Scenario scenario = scenario::parseScenario(paperObstaclesText(), "test.yaml");
  const SensorRig rig = sensorRigFor(scenario);
  sim::RenderOptions options = renderOptionsFor(scenario, 2);
  options.noise_sigma = 0.0;
  const sim::RenderWorld world = renderWorldFor(scenario);
  const CameraSensor sharp(world, rig.stereo[0], options, 0.0);
  const CameraSensor exposed(world, rig.stereo[0], options, 0.008);
  const BodyMotion turning = bodyAtStart(Eigen::Vector3d(0.0, 0.0, 2.0));
  const common::GrayImage still = sharp.take(Eigen::Isometry3d::Identity(), turning, 1.0, 0);
  const common::GrayImage blurred = exposed.take(Eigen::Isometry3d::Identity(), turning, 1.0, 0);
  EXPECT_LT(test::horizontalGradientEnergy(blurred), 0.7 * test::horizontalGradientEnergy(still));
  EXPECT_EQ(exposed.take(Eigen::Isometry3d::Identity(), bodyAtStart(), 1.0, 0), still);
}

}  // namespace
}  // namespace quadtrack::system
