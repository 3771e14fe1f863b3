#pragma once
// Initialisation of the stereo-inertial state while moving, from a short window of tracked
// stereo frames and the IMU between them:
//  1. structure: the first frame's stereo matches triangulated (metric, thanks to the
//     baseline), and every later frame's camera pose from them by PnP with RANSAC;
//  2. gyroscope bias: the rotations of the IMU preintegrations against those of the images,
//     min Σ‖Log(ΔR_ijᵀ R_iᵀ R_j) − J_Rg δb_g‖², one linear solve;
//  3. velocities and gravity: eq. (6)'s position and velocity rows with the visual poses are
//     linear in v_0…v_n and g (in the first body frame); least squares, then g refined on
//     the sphere |g| = 9.81 (two tangent directions, as VINS-Mono);
//  4. the world frame: z against gravity, yaw and position zero at the first frame.
// The accelerometer bias starts at zero; the sliding window estimates it.

#include <deque>
#include <string>
#include <vector>

#include "common/imu_sample.hpp"
#include "vio/euroc_dataset.hpp"
#include "vio/feature_tracker.hpp"
#include "vio/imu_preintegration.hpp"

namespace quadtrack::vio {

/// Settings of the moving-start initialisation.
struct StereoInertialInitializerOptions {
  int window_frames = 10;             ///< frames used, >= 3
  int min_pnp_inliers = 20;           ///< per frame
  double pnp_threshold_px = 2.0;      ///< RANSAC reprojection threshold
  double min_depth_m = 0.1;           ///< nearer or farther stereo points are not used
  double max_depth_m = 30.0;
  double gravity_m_s2 = 9.81;
  double max_gravity_mismatch = 0.15; ///< | |g_estimated| / |g| − 1 | allowed before refinement

  /// False, with the reason naming the field, for a value out of range.
  bool isValid(std::string* error) const;
};

/// The outcome of one attempt.
struct StereoInertialInitialization {
  bool ok = false;
  std::string reason;           ///< why not, when !ok
  NavState state;               ///< at the last frame of the window, world z up
  double gravity_estimate_m_s2 = 0.0;  ///< |g| of the unconstrained solve (a consistency check)
};

/// A body pose of the window, relative to the window's first body frame, metric.
struct WindowPose {
  std::int64_t t_ns = 0;
  Eigen::Matrix3d R_b0_b = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p_b0_b = Eigen::Vector3d::Zero();
};

/// Steps 2-4 alone, the inertial alignment: the gyroscope bias, the velocities and gravity
/// that make the IMU between `poses` (time order, at least 3; from the images, or any
/// source of metric poses) agree with them, and the world frame. Exposed so that it can be
/// checked on a real IMU with ground-truth poses.
StereoInertialInitialization alignInertial(const std::vector<WindowPose>& poses,
                                           const std::vector<common::ImuSample>& samples, const ImuNoise& noise,
                                           const StereoInertialInitializerOptions& options);

/// Initialises from `frames` (time order, at least window_frames of them; the last
/// window_frames are used) and the time-sorted IMU `samples` covering them.
StereoInertialInitialization initializeStereoInertial(const std::deque<TrackedFrame>& frames,
                                                      const std::vector<common::ImuSample>& samples,
                                                      const EurocCamera& left, const EurocCamera& right,
                                                      const ImuNoise& noise,
                                                      const StereoInertialInitializerOptions& options);

}  // namespace quadtrack::vio
