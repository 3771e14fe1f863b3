#pragma once
// Initialisation of the stereo-inertial state from a stationary start: while the IMU rests,
// its mean specific force is −g in the body frame (gravity direction and the accelerometer
// bias along it) and its mean rate is the gyroscope bias; the velocity is zero. Yaw and
// position are unobservable and set to zero, as every VIO does.
// Rest is judged by the images (features that do not move over the window) and by the IMU:
// a multicopter standing with its rotors turning vibrates its IMU by up to 1.5 m/s² and
// 0.1 rad/s (EuRoC V1_01's first seconds), so the IMU thresholds only exclude real motion.

#include <optional>
#include <string>
#include <vector>

#include "common/imu_sample.hpp"
#include "vio/feature_tracker.hpp"
#include "vio/imu_preintegration.hpp"

namespace quadtrack::vio {

/// When a stretch of IMU readings counts as stationary.
struct StationaryInitializerOptions {
  double window_s = 1.0;                    ///< length of IMU history averaged, s (> 0)
  double max_feature_motion_px = 2.0;       ///< median feature motion over the window, px
  int min_common_features = 20;             ///< features seen at both ends of the window
  double max_accel_std_m_s2 = 2.0;          ///< per-axis standard deviation of the specific force
  double max_gyro_std_rad_s = 0.2;          ///< per-axis standard deviation of the rate
  double max_gyro_mean_rad_s = 0.1;         ///< larger mean rates are motion, not bias
  double gravity_m_s2 = 9.81;               ///< |g| in the world frame
  double max_gravity_mismatch_m_s2 = 0.5;   ///< | |mean specific force| − |g| | allowed

  /// False, with the reason naming the field, for a value out of range.
  bool isValid(std::string* error) const;
};

/// The outcome of one attempt.
struct StationaryInitialization {
  bool ok = false;
  std::string reason;  ///< why not, when !ok ("moving: accel std 0.3 m/s² > 0.1", ...)
  NavState state;      ///< q_world_body levelled (yaw 0), p = 0, v = 0, biases estimated
  Eigen::Vector3d accel_std_m_s2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_std_rad_s = Eigen::Vector3d::Zero();
};

/// Initialises from the samples in [t_ns − window, t_ns] of the time-sorted `samples`.
StationaryInitialization initializeStationary(const std::vector<common::ImuSample>& samples, std::int64_t t_ns,
                                              const StationaryInitializerOptions& options);

/// Median image motion (px, at focal length focal_px) of the features present in both
/// frames, and their number; nullopt when none is.
std::optional<double> medianFeatureMotionPx(const TrackedFrame& earlier, const TrackedFrame& later, double focal_px,
                                            int* common_features);

}  // namespace quadtrack::vio
