#pragma once
// The VIO's YAML configuration (`quadtrack vio --config FILE`): every key optional, named as
// the options' fields, under three sections:
//   tracker:   {max_features, min_distance_px, quality_level, klt_window_px, pyramid_levels,
//               stereo_pyramid_levels, klt_max_iterations, klt_epsilon_px,
//               max_back_track_error_px, ransac_threshold_px, ransac_confidence,
//               max_stereo_epipolar_error_px, border_px}
//   estimator: {window_size, pixel_sigma_px, huber_threshold, max_iterations,
//               max_solver_time_s, num_threads, keyframe_parallax_px, max_keyframe_interval_s,
//               min_keyframe_tracked_ratio, min_depth_m, max_depth_m, outlier_threshold,
//               use_right_camera_in_other_frames, estimate_time_offset, max_time_offset_correction_s,
//               gravity_m_s2, min_tracked_landmarks, min_restart_landmarks,
//               max_gyro_bias_rad_s, max_accel_bias_m_s2,
//               max_speed_m_s, max_prediction_jump_m}
//   imu_noise: {gyroscope_noise_density, accelerometer_noise_density, gyroscope_random_walk,
//               accelerometer_random_walk}  (given: used as is, instead of the dataset's sensor.yaml)
//              and {gap_interval_s, gap_angular_acceleration_rad_s2, gap_jerk_m_s3} (lost readings)
//   dataset_noise_inflation: 10  (factor on the dataset's white-noise densities)
//   camera_time_offset: 0  (s the image stamps are late on the IMU's clock; subtracted)
// Unknown keys and invalid values are errors naming the file, line and key.

#include <string>

#include "vio/stereo_inertial_odometry.hpp"

namespace quadtrack::vio {

/// Reads a configuration file over the defaults; throws common::InputError when invalid.
VioOptions readVioConfig(const std::string& path);

/// Parses configuration text (source names it in errors); throws common::InputError.
VioOptions parseVioConfig(const std::string& text, const std::string& source);

}  // namespace quadtrack::vio
