#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "common/rotation.hpp"
#include "support/recorded_data.hpp"
#include "support/synthetic_motion.hpp"
#include "vio/euroc_dataset.hpp"
#include "vio/stereo_inertial_initializer.hpp"

namespace quadtrack::vio {
namespace {

using Eigen::Vector3d;

// A forward-looking stereo pair (camera z along body x) with a 0.11 m baseline.
EurocCamera forwardCamera(const std::string& name, double y_body_m) {
  EurocCamera camera;
  camera.name = name;
  camera.intrinsics.fx = camera.intrinsics.fy = 400.0;
  camera.intrinsics.cx = 320.0, camera.intrinsics.cy = 240.0;
  camera.width = 640, camera.height = 480, camera.rate_hz = 20.0;
  Eigen::Matrix3d R_body_cam;
  R_body_cam << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  camera.T_body_cam.linear() = R_body_cam;
  camera.T_body_cam.translation() = Vector3d(0.05, y_body_m, 0.0);
  return camera;
}

struct InitializationScene {
  test::SyntheticMotion motion;
  EurocCamera left = forwardCamera("cam0", 0.055), right = forwardCamera("cam1", -0.055);
  std::vector<Vector3d> points_world;
  std::vector<common::ImuSample> imu;
  std::deque<TrackedFrame> frames;
  ImuBias bias;
  double t_first = 0.2, t_last = 0.65;

  InitializationScene() {
    bias.gyroscope = Vector3d(0.01, -0.02, 0.015);
    std::mt19937 rng(4);
    std::uniform_real_distribution<double> lateral(-0.6, 0.6), depth(3.0, 6.0);
    const Eigen::Matrix3d R0 = motion.rotation(t_first);
    for (int k = 0; k < 200; ++k) {
      const double d = depth(rng);
      points_world.push_back(motion.position(t_first) + R0 * (d * Vector3d(1.0, lateral(rng), lateral(rng))));
    }
    for (double t = t_first - 0.1; t <= t_last + 0.1; t += 0.005) imu.push_back(motion.sample(t, bias));
    for (int k = 0; k < 10; ++k) frames.push_back(frameAt(t_first + 0.05 * k));
  }

  TrackedFrame frameAt(double t) const {
    TrackedFrame frame;
    frame.t_ns = std::llround(t * 1e9);
    Eigen::Isometry3d T_world_body = Eigen::Isometry3d::Identity();
    T_world_body.linear() = motion.rotation(t);
    T_world_body.translation() = motion.position(t);
    for (std::size_t id = 0; id < points_world.size(); ++id) {
      const Vector3d p_left = (T_world_body * left.T_body_cam).inverse() * points_world[id];
      const Vector3d p_right = (T_world_body * right.T_body_cam).inverse() * points_world[id];
      if (p_left.z() < 0.5 || p_right.z() < 0.5) continue;
      TrackedFeature feature;
      feature.id = static_cast<std::int64_t>(id);
      feature.xy_left_norm = p_left.head<2>() / p_left.z();
      feature.has_right = true;
      feature.xy_right_norm = p_right.head<2>() / p_right.z();
      frame.features.push_back(feature);
    }
    return frame;
  }
};

// From exact images and IMU of a vehicle already moving at ~1 m/s: the gyroscope bias, the
// gravity direction and the velocity at the last frame come out as the truth's (up to the
// yaw and position the world frame is free in).
TEST(StereoInertialInitializer, RecoversGravityVelocityAndGyroBiasWhileMoving) {
  const InitializationScene scene;
  const StereoInertialInitialization init = initializeStereoInertial(
      scene.frames, scene.imu, scene.left, scene.right, ImuNoise{}, StereoInertialInitializerOptions{});
  ASSERT_TRUE(init.ok) << init.reason;
  EXPECT_NEAR(init.gravity_estimate_m_s2, 9.81, 0.05);
  EXPECT_LT((init.state.bias.gyroscope - scene.bias.gyroscope).norm(), 1e-4);
  const Eigen::Quaterniond q_truth(scene.motion.rotation(scene.t_last));
  const Vector3d up_body_estimate = init.state.q_world_body.conjugate() * Vector3d::UnitZ();
  const Vector3d up_body_truth = q_truth.conjugate() * Vector3d::UnitZ();
  EXPECT_LT(std::acos(std::min(1.0, up_body_estimate.dot(up_body_truth))), 1e-3);  // rad
  const Vector3d v_body_estimate = init.state.q_world_body.conjugate() * init.state.v_world;
  const Vector3d v_body_truth = q_truth.conjugate() * scene.motion.velocity(scene.t_last);
  EXPECT_GT(v_body_truth.norm(), 0.5);
  EXPECT_LT((v_body_estimate - v_body_truth).norm(), 0.01);
}

TEST(StereoInertialInitializer, WaitsForItsWindowAndRefusesAnEmptyView) {
  InitializationScene scene;
  std::deque<TrackedFrame> few(scene.frames.begin(), scene.frames.begin() + 5);
  const auto waiting = initializeStereoInertial(few, scene.imu, scene.left, scene.right, ImuNoise{}, {});
  EXPECT_FALSE(waiting.ok);
  EXPECT_NE(waiting.reason.find("collecting"), std::string::npos) << waiting.reason;
  for (TrackedFrame& frame : scene.frames) frame.features.resize(8);
  const auto blind = initializeStereoInertial(scene.frames, scene.imu, scene.left, scene.right, ImuNoise{}, {});
  EXPECT_FALSE(blind.ok);
  EXPECT_NE(blind.reason.find("PnP"), std::string::npos) << blind.reason;
  StereoInertialInitializerOptions options;
  std::string error;
  options.window_frames = 2;
  EXPECT_FALSE(options.isValid(&error));
  EXPECT_NE(error.find("window_frames"), std::string::npos);
}

/// What the inertial alignment gets wrong over windows of a recorded flight.
struct AlignmentErrors {
  std::vector<double> tilt_deg;            ///< gravity direction in the body, estimate vs truth
  std::vector<double> bias_tilt_deg;       ///< the tilt the accelerometer bias across gravity explains
  std::vector<double> speed_error_m_s;     ///< body-frame velocity at the window's end
  std::vector<double> gyro_bias_error_rad_s;
  int failures = 0;
};

/// The alignment over windows of 10 ground-truth poses 25 ms apart (one a second) with the
/// recorded IMU, the accelerometer bias of the truth's first state removed when asked.
AlignmentErrors alignRecordedWindows(const EurocDataset& dataset, bool remove_accelerometer_bias) {
  const auto& truth = dataset.ground_truth;
  std::vector<common::ImuSample> samples = dataset.imu_samples;
  if (remove_accelerometer_bias) {
    for (common::ImuSample& sample : samples) sample.accel_imu -= truth.front().accelerometer_bias;
  }
  AlignmentErrors errors;
  const auto degrees = [](double rad) { return rad * 180.0 / std::numbers::pi; };
  for (std::size_t start = 0; start + 9 < truth.size(); start += 40) {
    if (truth[start + 9].t_ns > samples.back().t_ns) break;  // the IMU covers the first 40 s
    const Eigen::Matrix3d R_world_b0 = truth[start].q_world_body.toRotationMatrix();
    std::vector<WindowPose> poses;
    for (std::size_t k = start; k < start + 10; ++k) {
      poses.push_back({truth[k].t_ns, R_world_b0.transpose() * truth[k].q_world_body.toRotationMatrix(),
                       R_world_b0.transpose() * (truth[k].p_world_body - truth[start].p_world_body)});
    }
    const StereoInertialInitialization init =
        alignInertial(poses, samples, ImuNoise::fromEuroc(dataset.imu), StereoInertialInitializerOptions{});
    if (!init.ok) {
      ++errors.failures;
      continue;
    }
    const GroundTruthState& last = truth[start + 9];
    const Eigen::Matrix3d R_estimate = init.state.q_world_body.toRotationMatrix();
    const Eigen::Matrix3d R_truth = last.q_world_body.toRotationMatrix();
    const Eigen::Vector3d up_estimate = R_estimate.transpose() * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d up_truth = R_truth.transpose() * Eigen::Vector3d::UnitZ();
    errors.tilt_deg.push_back(degrees(std::acos(std::clamp(up_estimate.dot(up_truth), -1.0, 1.0))));
    const Eigen::Vector3d b = remove_accelerometer_bias ? Eigen::Vector3d::Zero() : last.accelerometer_bias;
    errors.bias_tilt_deg.push_back(degrees(std::atan((b - b.dot(up_truth) * up_truth).norm() / 9.81)));
    errors.speed_error_m_s.push_back((R_estimate.transpose() * init.state.v_world - R_truth.transpose() * last.v_world).norm());
    errors.gyro_bias_error_rad_s.push_back((init.state.bias.gyroscope - last.gyroscope_bias).norm());
  }
  return errors;
}

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  return values.empty() ? std::numeric_limits<double>::quiet_NaN() : values[values.size() / 2];
}

// Initialisation while moving, from the real IMU of EuRoC V1_02 (about 1 m/s) with its
// ground-truth poses in place of the images': 39 windows of 0.225 s. The velocity comes out
// within 1 cm/s and the gyroscope bias (0.078 rad/s) within 6e-3 rad/s in every window.
// Gravity's direction is off by the tilt that the accelerometer bias (0.14 m/s², which the
// alignment leaves to the sliding window) explains, 0.78°: with that bias removed from the
// readings, the median tilt falls to a third. What is left (0.25° median) matches the
// ground truth's own attitude inconsistency in the eq. (6) check of test_imu_preintegration.
TEST(StereoInertialInitializer, AlignsTheRealImuOfAMovingFlight) {
  const std::filesystem::path folder = test::recordedDataFolder() / "euroc_v102_imu_gt";
  if (!std::filesystem::is_directory(folder)) GTEST_SKIP() << "no recorded data at " << folder;
  const EurocDataset dataset = readEurocDataset(folder);
  const AlignmentErrors raw = alignRecordedWindows(dataset, false);
  EXPECT_EQ(raw.failures, 0);
  ASSERT_EQ(raw.tilt_deg.size(), 39U);
  for (std::size_t k = 0; k < raw.tilt_deg.size(); ++k) {
    EXPECT_LT(raw.speed_error_m_s[k], 0.01) << "window " << k;
    EXPECT_LT(raw.gyro_bias_error_rad_s[k], 6e-3) << "window " << k;
  }
  const double bias_tilt = median(raw.bias_tilt_deg);
  EXPECT_NEAR(median(raw.tilt_deg), bias_tilt, 0.1);
  const AlignmentErrors unbiased = alignRecordedWindows(dataset, true);
  EXPECT_EQ(unbiased.failures, 0);
  EXPECT_LT(median(unbiased.tilt_deg), 0.4 * bias_tilt);
  RecordProperty("median_tilt_deg", std::to_string(median(raw.tilt_deg)));
  RecordProperty("median_tilt_without_accel_bias_deg", std::to_string(median(unbiased.tilt_deg)));
  RecordProperty("median_speed_error_m_s", std::to_string(median(raw.speed_error_m_s)));
}

}  // namespace
}  // namespace quadtrack::vio
