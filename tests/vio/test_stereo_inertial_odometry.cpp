#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>

#include "common/input_error.hpp"
#include "support/recorded_data.hpp"
#include "vio/euroc_dataset.hpp"
#include "vio/stereo_inertial_odometry.hpp"
#include "vio/vio_config.hpp"

namespace quadtrack::vio {
namespace {

namespace fs = std::filesystem;

fs::path recordedV101() { return test::recordedDataFolder() / "euroc_v101_micro"; }

// The ground-truth state nearest in time to t_ns.
const GroundTruthState& nearestTruth(const EurocDataset& dataset, std::int64_t t_ns) {
  const auto& truth = dataset.ground_truth;
  const auto it = std::min_element(truth.begin(), truth.end(), [t_ns](const auto& a, const auto& b) {
    return std::llabs(a.t_ns - t_ns) < std::llabs(b.t_ns - t_ns);
  });
  return *it;
}

// The world's up direction seen in the body frame.
Eigen::Vector3d upInBody(const Eigen::Quaterniond& q_world_body) { return q_world_body.conjugate() * Eigen::Vector3d::UnitZ(); }

// EuRoC V1_01's first 4.7 s: the vehicle stands on the floor with its rotors turning. The
// VIO starts once the images have been still for 1 s, with gravity within 1° of the ground
// truth's, and its position then stays within 2 cm (the ground truth moves 2 mm).
TEST(StereoInertialOdometry, InitialisesFromTheStationaryStartOfRecordedV101) {
  if (!fs::is_directory(recordedV101())) GTEST_SKIP() << "no recorded data at " << recordedV101() << " (set QUADTRACK_DATA_DIR)";
  const EurocDataset dataset = readEurocDataset(recordedV101());
  const VioRun run = runVio(dataset, VioOptions{});
  EXPECT_EQ(dataset.missing_images[1], 4u);  // listed in cam1/data.csv after the last file
  EXPECT_EQ(run.stereo_pairs, 95);
  EXPECT_EQ(run.unpaired_images, 0);
  EXPECT_EQ(run.resets, 0);
  const VioFrameResult* first = nullptr;
  double largest_drift_m = 0.0, largest_speed_m_s = 0.0;
  for (const VioFrameResult& frame : run.frames) {
    if (frame.estimate.status != EstimatorStatus::kTracking) continue;
    if (first == nullptr) first = &frame;
    largest_drift_m = std::max(largest_drift_m, (frame.estimate.state.p_world_body - first->estimate.state.p_world_body).norm());
    largest_speed_m_s = std::max(largest_speed_m_s, frame.estimate.state.v_world.norm());
  }
  ASSERT_NE(first, nullptr) << "never initialised";
  const double start_s = 1e-9 * static_cast<double>(first->estimate.t_ns - run.frames.front().estimate.t_ns);
  EXPECT_LT(start_s, 2.0);
  const GroundTruthState& truth = nearestTruth(dataset, first->estimate.t_ns);
  const double gravity_error_deg =
      std::acos(std::clamp(upInBody(first->estimate.state.q_world_body).dot(upInBody(truth.q_world_body)), -1.0, 1.0)) *
      180.0 / M_PI;
  RecordProperty("gravity_error_deg", std::to_string(gravity_error_deg));
  RecordProperty("drift_m", std::to_string(largest_drift_m));
  std::cout << "initialised after " << start_s << " s, gravity error " << gravity_error_deg << " deg, drift "
            << largest_drift_m << " m, largest speed " << largest_speed_m_s << " m/s\n";
  EXPECT_LT(gravity_error_deg, 1.0);
  EXPECT_LT(largest_drift_m, 0.02);
  // 2 cm over the ~3 s tracked bounds the mean speed by ~7 mm/s; allow noise around it.
  EXPECT_LT(largest_speed_m_s, 0.05);
}

// The estimator's outputs over recorded V1_01, each tracked frame first passed to edit(k, frame).
std::vector<EstimatorOutput> estimateRecordedV101(const std::function<void(std::size_t, TrackedFrame*)>& edit,
                                                  int* resets) {
  const EurocDataset dataset = readEurocDataset(recordedV101());
  const VioOptions options;
  FeatureTracker tracker(options.tracker, dataset.cameras[0], dataset.cameras[1]);
  SlidingWindowEstimator estimator(estimatorOptionsFor(options, dataset), dataset.cameras[0], dataset.cameras[1]);
  std::size_t imu = 0;
  std::vector<EstimatorOutput> outputs;
  for (std::size_t k = 0; k < dataset.images[0].size(); ++k) {
    const EurocImage& left = dataset.images[0][k];
    const auto right = std::find_if(dataset.images[1].begin(), dataset.images[1].end(),
                                    [&](const EurocImage& image) { return image.t_ns == left.t_ns; });
    if (right == dataset.images[1].end()) continue;
    while (imu < dataset.imu_samples.size() && dataset.imu_samples[imu].t_ns <= left.t_ns + 5'000'000) {
      estimator.addImu(dataset.imu_samples[imu++]);
    }
    TrackResult tracked = tracker.track(left.t_ns, loadEurocImage(left), loadEurocImage(*right));
    EXPECT_TRUE(tracked.ok()) << tracked.message;
    edit(outputs.size(), &tracked.frame);
    outputs.push_back(estimator.addFrame(tracked.frame));
  }
  *resets = estimator.resetCount();
  return outputs;
}

// A frame without features is a failure: the window is reset, and the next frames restart
// from the last good state instead of waiting for a new stationary start.
TEST(StereoInertialOdometry, ResetsOnALostFrameAndRestartsFromTheLastGoodState) {
  if (!fs::is_directory(recordedV101())) GTEST_SKIP() << "no recorded data at " << recordedV101() << " (set QUADTRACK_DATA_DIR)";
  int resets = 0;
  const std::vector<EstimatorOutput> outputs = estimateRecordedV101(
      [](std::size_t k, TrackedFrame* frame) {
        if (k == 60) frame->features.clear();  // the images go blank
      },
      &resets);
  ASSERT_GT(outputs.size(), 62u);
  ASSERT_EQ(outputs[59].status, EstimatorStatus::kTracking);
  EXPECT_EQ(outputs[60].status, EstimatorStatus::kReset);
  EXPECT_NE(outputs[60].message.find("landmarks tracked"), std::string::npos) << outputs[60].message;
  EXPECT_EQ(outputs[61].status, EstimatorStatus::kTracking);
  EXPECT_EQ(resets, 1);
  EXPECT_LT((outputs[61].state.p_world_body - outputs[59].state.p_world_body).norm(), 0.01);
  EXPECT_EQ(outputs.back().status, EstimatorStatus::kTracking);
}

// After a reset, frames with too few steady stereo features to hold a window do not restart
// it: too few (between min_tracked_landmarks and min_restart_landmarks), or only corners new
// in this frame (a front end that loses its tracks every frame, as in front of a near wall).
// Restarted on them, the window would reset again at once. The first frame with enough
// features tracked over 3 frames restarts it.
TEST(StereoInertialOdometry, ARestartWaitsForEnoughSteadyStereoFeatures) {
  if (!fs::is_directory(recordedV101())) GTEST_SKIP() << "no recorded data at " << recordedV101() << " (set QUADTRACK_DATA_DIR)";
  const SlidingWindowOptions defaults;
  const std::size_t few = static_cast<std::size_t>(defaults.min_tracked_landmarks + defaults.min_restart_landmarks) / 2;
  int resets = 0;
  const std::vector<EstimatorOutput> outputs = estimateRecordedV101(
      [few](std::size_t k, TrackedFrame* frame) {
        if (k == 60) frame->features.clear();
        if ((k == 61 || k == 62) && frame->features.size() > few) frame->features.resize(few);
        if (k == 63 || k == 64) {
          for (TrackedFeature& feature : frame->features) feature.track_length = 1;
        }
      },
      &resets);
  ASSERT_GT(outputs.size(), 66u);
  EXPECT_EQ(outputs[60].status, EstimatorStatus::kReset);
  for (std::size_t k = 61; k <= 64; ++k) {
    EXPECT_EQ(outputs[k].status, EstimatorStatus::kInitializing) << k;
    EXPECT_NE(outputs[k].message.find("waiting to restart"), std::string::npos) << outputs[k].message;
  }
  EXPECT_EQ(outputs[65].status, EstimatorStatus::kTracking);
  EXPECT_EQ(resets, 1);
  // At rest on the floor: carried over 0.3 s on the IMU, within 1 cm.
  EXPECT_LT((outputs[65].state.p_world_body - outputs[59].state.p_world_body).norm(), 0.01);
  EXPECT_EQ(outputs.back().status, EstimatorStatus::kTracking);
}

TEST(VioConfig, ReadsEveryKeyAndRejectsUnknownOnes) {
  const VioOptions options = parseVioConfig(
      "tracker:\n  max_features: 200\nestimator:\n  window_size: 8\n  huber_threshold: 2.0\n"
      "  estimate_time_offset: true\n  max_time_offset_correction_s: 0.02\n"
      "imu_noise:\n  accelerometer_noise_density: 0.01\n",
      "vio.yaml");
  EXPECT_TRUE(options.estimator.estimate_time_offset);
  EXPECT_DOUBLE_EQ(options.estimator.max_time_offset_correction_s, 0.02);
  EXPECT_EQ(options.tracker.max_features, 200);
  EXPECT_EQ(options.estimator.window_size, 8);
  EXPECT_DOUBLE_EQ(options.estimator.huber_threshold, 2.0);
  EXPECT_DOUBLE_EQ(options.estimator.imu_noise.accelerometer_noise_density, 0.01);
  EXPECT_FALSE(options.imu_noise_from_dataset);
  try {
    parseVioConfig("estimator:\n  window_size: 8\n  windw: 3\n", "vio.yaml");
    FAIL() << "an unknown key was accepted";
  } catch (const common::InputError& error) {
    EXPECT_NE(std::string(error.what()).find("vio.yaml:3"), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find("windw"), std::string::npos) << error.what();
  }
  EXPECT_THROW(parseVioConfig("estimator:\n  window_size: 1\n", "vio.yaml"), common::InputError);
  EXPECT_THROW(parseVioConfig("tracker:\n  max_features: many\n", "vio.yaml"), common::InputError);
}

TEST(SlidingWindowOptions, ValidationNamesTheField) {
  SlidingWindowOptions options;
  std::string error;
  EXPECT_TRUE(options.isValid(&error));
  options.max_depth_m = options.min_depth_m;
  EXPECT_FALSE(options.isValid(&error));
  EXPECT_NE(error.find("max_depth_m"), std::string::npos);
  options = SlidingWindowOptions{};
  options.imu_noise.gyroscope_noise_density = -1.0;
  EXPECT_FALSE(options.isValid(&error));
  EXPECT_NE(error.find("imu_noise.gyroscope_noise_density"), std::string::npos);
  options = SlidingWindowOptions{};
  options.max_time_offset_correction_s = 0.0;
  EXPECT_FALSE(options.isValid(&error));
  EXPECT_NE(error.find("max_time_offset_correction_s"), std::string::npos);
}

}  // namespace
}  // namespace quadtrack::vio
