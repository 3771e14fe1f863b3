#include <gtest/gtest.h>

#include <random>

#include "common/rotation.hpp"
#include "support/synthetic_motion.hpp"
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

}  // namespace
}  // namespace quadtrack::vio
