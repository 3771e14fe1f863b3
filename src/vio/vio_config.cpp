#include "vio/vio_config.hpp"

#include "common/file_io.hpp"
#include "common/input_error.hpp"
#include "common/yaml_reader.hpp"

namespace quadtrack::vio {

namespace {

using common::YamlMap;

void readDouble(YamlMap& map, const char* key, double* field) {
  if (auto value = map.optional(key)) *field = value->asDouble();
}

void readInt(YamlMap& map, const char* key, int* field) {
  if (auto value = map.optional(key)) {
    const std::int64_t number = value->asInt64();
    if (number < -1'000'000 || number > 1'000'000) value->fail("expected a whole number within ±1e6");
    *field = static_cast<int>(number);
  }
}

void readTracker(YamlMap map, FeatureTrackerOptions* o) {
  readInt(map, "max_features", &o->max_features);
  readDouble(map, "min_distance_px", &o->min_distance_px);
  readDouble(map, "quality_level", &o->quality_level);
  readInt(map, "klt_window_px", &o->klt_window_px);
  readInt(map, "pyramid_levels", &o->pyramid_levels);
  readInt(map, "stereo_pyramid_levels", &o->stereo_pyramid_levels);
  readInt(map, "klt_max_iterations", &o->klt_max_iterations);
  readDouble(map, "klt_epsilon_px", &o->klt_epsilon_px);
  readDouble(map, "max_back_track_error_px", &o->max_back_track_error_px);
  readDouble(map, "ransac_threshold_px", &o->ransac_threshold_px);
  readDouble(map, "ransac_confidence", &o->ransac_confidence);
  readDouble(map, "max_stereo_epipolar_error_px", &o->max_stereo_epipolar_error_px);
  readInt(map, "border_px", &o->border_px);
  map.finish();
}

void readEstimator(YamlMap map, SlidingWindowOptions* o) {
  readInt(map, "window_size", &o->window_size);
  readDouble(map, "pixel_sigma_px", &o->pixel_sigma_px);
  readDouble(map, "huber_threshold", &o->huber_threshold);
  readInt(map, "max_iterations", &o->max_iterations);
  readDouble(map, "max_solver_time_s", &o->max_solver_time_s);
  readInt(map, "num_threads", &o->num_threads);
  readDouble(map, "keyframe_parallax_px", &o->keyframe_parallax_px);
  readDouble(map, "max_keyframe_interval_s", &o->max_keyframe_interval_s);
  readDouble(map, "min_keyframe_tracked_ratio", &o->min_keyframe_tracked_ratio);
  readDouble(map, "min_depth_m", &o->min_depth_m);
  readDouble(map, "max_depth_m", &o->max_depth_m);
  readDouble(map, "outlier_threshold", &o->outlier_threshold);
  if (auto value = map.optional("use_right_camera_in_other_frames")) o->use_right_camera_in_other_frames = value->asBool();
  if (auto value = map.optional("estimate_time_offset")) o->estimate_time_offset = value->asBool();
  readDouble(map, "max_time_offset_correction_s", &o->max_time_offset_correction_s);
  readDouble(map, "gravity_m_s2", &o->gravity_m_s2);
  readInt(map, "min_tracked_landmarks", &o->min_tracked_landmarks);
  readInt(map, "min_restart_landmarks", &o->min_restart_landmarks);
  readDouble(map, "max_gyro_bias_rad_s", &o->max_gyro_bias_rad_s);
  readDouble(map, "max_accel_bias_m_s2", &o->max_accel_bias_m_s2);
  readDouble(map, "max_speed_m_s", &o->max_speed_m_s);
  readDouble(map, "max_prediction_jump_m", &o->max_prediction_jump_m);
  map.finish();
}

void readImuNoise(YamlMap map, ImuNoise* o) {
  readDouble(map, "gyroscope_noise_density", &o->gyroscope_noise_density);
  readDouble(map, "accelerometer_noise_density", &o->accelerometer_noise_density);
  readDouble(map, "gyroscope_random_walk", &o->gyroscope_random_walk);
  readDouble(map, "accelerometer_random_walk", &o->accelerometer_random_walk);
  readDouble(map, "gap_interval_s", &o->gap_interval_s);
  readDouble(map, "gap_angular_acceleration_rad_s2", &o->gap_angular_acceleration_rad_s2);
  readDouble(map, "gap_jerk_m_s3", &o->gap_jerk_m_s3);
  map.finish();
}

}  // namespace

VioOptions parseVioConfig(const std::string& text, const std::string& source) {
  VioOptions options;
  YamlMap root = common::parseYamlDocument(text, source);
  if (auto tracker = root.optional("tracker")) readTracker(tracker->asMap(), &options.tracker);
  if (auto estimator = root.optional("estimator")) readEstimator(estimator->asMap(), &options.estimator);
  if (auto inflation = root.optional("dataset_noise_inflation")) options.dataset_noise_inflation = inflation->asDouble();
  if (auto offset = root.optional("camera_time_offset")) options.camera_time_offset_s = offset->asDouble();
  if (auto noise = root.optional("imu_noise")) {
    readImuNoise(noise->asMap(), &options.estimator.imu_noise);
    options.imu_noise_from_dataset = false;
  }
  root.finish();
  std::string error;
  if (!options.isValid(&error)) throw common::InputError(source + ": " + error);
  return options;
}

VioOptions readVioConfig(const std::string& path) { return parseVioConfig(common::readFile(path, 1 << 20), path); }

}  // namespace quadtrack::vio
