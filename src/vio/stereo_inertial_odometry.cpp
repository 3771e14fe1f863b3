#include "vio/stereo_inertial_odometry.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "common/input_error.hpp"

namespace quadtrack::vio {

namespace {

double millisecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
}

double mean(const std::vector<double>& values) {
  double sum = 0.0;
  for (double value : values) sum += value;
  return values.empty() ? 0.0 : sum / static_cast<double>(values.size());
}

// The p-th percentile (0..100) by nearest rank; 0 for no values.
double percentile(std::vector<double> values, double p) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const auto rank = static_cast<std::size_t>(std::ceil(p / 100.0 * static_cast<double>(values.size())));
  return values[std::clamp<std::size_t>(rank, 1, values.size()) - 1];
}

}  // namespace

bool VioOptions::isValid(std::string* error) const {
  std::string inner;
  if (!tracker.isValid(&inner)) {
    if (error != nullptr) *error = "tracker." + inner;
    return false;
  }
  if (!estimator.isValid(&inner)) {
    if (error != nullptr) *error = "estimator." + inner;
    return false;
  }
  if (!std::isfinite(dataset_noise_inflation) || dataset_noise_inflation <= 0.0) {
    if (error != nullptr) *error = "dataset_noise_inflation must be > 0";
    return false;
  }
  if (!(std::abs(camera_time_offset_s) <= 0.1)) {
    if (error != nullptr) *error = "camera_time_offset must be in [-0.1, 0.1] s";
    return false;
  }
  // A restart needs that many tracked features in a frame: more than the tracker keeps would
  // never restart after a reset.
  if (estimator.min_restart_landmarks > tracker.max_features) {
    if (error != nullptr) *error = "estimator.min_restart_landmarks must be at most tracker.max_features";
    return false;
  }
  return true;
}

SlidingWindowOptions estimatorOptionsFor(const VioOptions& options, const EurocDataset& dataset) {
  return estimatorOptionsFor(options, dataset.imu);
}

SlidingWindowOptions estimatorOptionsFor(const VioOptions& options, const EurocImu& imu) {
  SlidingWindowOptions estimator = options.estimator;
  if (!options.imu_noise_from_dataset) return estimator;
  estimator.imu_noise = ImuNoise::fromEuroc(imu);
  estimator.imu_noise.gyroscope_noise_density *= options.dataset_noise_inflation;
  estimator.imu_noise.accelerometer_noise_density *= options.dataset_noise_inflation;
  return estimator;
}

std::vector<StampedPose> estimatedTrajectory(const VioRun& run) {
  std::vector<StampedPose> poses;
  for (const VioFrameResult& frame : run.frames) {
    const EstimatorOutput& e = frame.estimate;
    if (e.status == EstimatorStatus::kTracking) poses.push_back({e.t_ns, e.state.p_world_body, e.state.q_world_body});
  }
  return poses;
}

std::vector<StampedPose> groundTruthTrajectory(const EurocDataset& dataset) {
  std::vector<StampedPose> poses;
  for (const GroundTruthState& state : dataset.ground_truth) {
    poses.push_back({state.t_ns, state.p_world_body, state.q_world_body});
  }
  return poses;
}

VioTimings summarizeTimings(const VioRun& run) {
  std::vector<double> total_ms, front_ms, back_ms;
  for (const VioFrameResult& frame : run.frames) {
    front_ms.push_back(frame.front_end_ms);
    back_ms.push_back(frame.back_end_ms);
    total_ms.push_back(frame.front_end_ms + frame.back_end_ms);
  }
  return {mean(total_ms), percentile(total_ms, 50), percentile(total_ms, 99), mean(front_ms), mean(back_ms)};
}

StereoInertialOdometry::StereoInertialOdometry(const FeatureTrackerOptions& tracker,
                                               const SlidingWindowOptions& estimator, const EurocCamera& left,
                                               const EurocCamera& right)
    : tracker_(tracker, left, right), estimator_(estimator, left, right) {}

void StereoInertialOdometry::restart() {
  tracker_.reset();
  estimator_.restart();
}

VioFrameResult StereoInertialOdometry::addStereoPair(std::int64_t t_ns, const common::GrayImage& left,
                                                     const common::GrayImage& right) {
  VioFrameResult result;
  const auto front_start = std::chrono::steady_clock::now();
  const TrackResult tracked = tracker_.track(t_ns, left, right);
  result.front_end_ms = millisecondsSince(front_start);
  result.track_status = tracked.status;
  result.message = tracked.message;
  result.estimate.t_ns = t_ns;
  if (!tracked.ok()) return result;
  result.front_end = tracked.frame.stats;
  const auto back_start = std::chrono::steady_clock::now();
  result.estimate = estimator_.addFrame(tracked.frame);
  result.back_end_ms = millisecondsSince(back_start);
  return result;
}

VioRun runVio(const EurocDataset& dataset, const VioOptions& options,
              const std::function<void(const VioFrameResult&)>& on_frame) {
  std::string error;
  if (!options.isValid(&error)) throw std::invalid_argument("vio options: " + error);
  if (dataset.cameras.size() < 2) {
    throw common::InputError(dataset.folder.string() + ": a stereo dataset needs mav0/cam0 and mav0/cam1");
  }
  StereoInertialOdometry odometry(options.tracker, estimatorOptionsFor(options, dataset), dataset.cameras[0],
                                  dataset.cameras[1]);
  VioRun run;
  const std::vector<EurocImage>& left_images = dataset.images[0];
  const std::vector<EurocImage>& right_images = dataset.images[1];
  std::size_t right = 0, imu = 0;
  // The dataset's calibrated shift (t_imu = t_cam + timeshift), and the configuration's on top.
  const double offset_s = options.camera_time_offset_s - dataset.cameras[0].timeshift_cam_imu_s;
  const std::int64_t offset_ns = std::llround(offset_s * 1e9);
  for (std::size_t left_index = 0; left_index < left_images.size(); ++left_index) {
    const EurocImage& left = left_images[left_index];
    while (right < right_images.size() && right_images[right].t_ns < left.t_ns) {
      ++right;
      ++run.unpaired_images;
    }
    if (right == right_images.size() || right_images[right].t_ns != left.t_ns) {
      ++run.unpaired_images;
      continue;
    }
    const std::size_t right_index = right++;
    ++run.stereo_pairs;
    const std::int64_t t_ns = left.t_ns - offset_ns;  // the exposure's time on the IMU's clock
    while (imu < dataset.imu_samples.size() && dataset.imu_samples[imu].t_ns <= t_ns) {
      odometry.addImu(dataset.imu_samples[imu++]);
    }
    // One more reading past the frame lets the preintegration interpolate at its time.
    if (imu < dataset.imu_samples.size()) odometry.addImu(dataset.imu_samples[imu++]);
    VioFrameResult result = odometry.addStereoPair(t_ns, loadDatasetImage(dataset, 0, left_index),
                                                   loadDatasetImage(dataset, 1, right_index));
    if (!result.ok()) {
      throw common::InputError(left.path.string() + " (the pair at " + std::to_string(left.t_ns) + " ns): " + result.message);
    }
    if (on_frame) on_frame(result);
    run.frames.push_back(std::move(result));
  }
  run.unpaired_images += static_cast<int>(right_images.size() - right);
  run.resets = odometry.resetCount();
  return run;
}

}  // namespace quadtrack::vio
