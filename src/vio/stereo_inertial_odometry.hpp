#pragma once
// The whole VIO: the feature tracker and the sliding-window estimator as one stream of IMU
// readings and stereo pairs (StereoInertialOdometry, what the closed loop runs), and the same
// stream over a EuRoC-format dataset (runVio, what `quadtrack vio` runs); per-frame timings
// of the front and back end are measured.

#include <functional>
#include <string>
#include <vector>

#include "vio/euroc_dataset.hpp"
#include "vio/feature_tracker.hpp"
#include "vio/sliding_window_estimator.hpp"
#include "vio/trajectory_file.hpp"

namespace quadtrack::vio {

/// Settings of the front and back end.
struct VioOptions {
  FeatureTrackerOptions tracker;
  SlidingWindowOptions estimator;
  /// Take the IMU noise densities from the dataset's imu0/sensor.yaml instead of
  /// estimator.imu_noise.
  bool imu_noise_from_dataset = true;
  /// Factor on the dataset's white-noise densities (random walks are kept). Kalibr's
  /// densities are measured at rest; in flight, and on a multicopter standing with its rotors
  /// turning, vibration and unmodelled IMU errors are larger (the eq. (6) residual of EuRoC
  /// V1_01's ground truth is 3.7× its covariance at 50 ms and grows with the interval), and
  /// an IMU trusted at the datasheet's level drags the biases away from the images' evidence.
  double dataset_noise_inflation = 10.0;
  /// s by which the cameras' stamps are late on the IMU's clock (image stamp minus the
  /// exposure's middle; Kalibr's timeshift_cam_imu with the opposite sign): subtracted from
  /// every pair's stamp before it meets the IMU, on top of a dataset's own timeshift_cam_imu.
  /// 0 for a rig whose clocks agree.
  double camera_time_offset_s = 0.0;

  /// False, with the reason naming the field, for a value out of range.
  bool isValid(std::string* error) const;
};

/// One processed stereo frame.
struct VioFrameResult {
  TrackStatus track_status = TrackStatus::kOk;  ///< the front end's; not ok: the frame was refused
  std::string message;                          ///< why the front end refused it
  EstimatorOutput estimate;
  FrontEndStats front_end;
  double front_end_ms = 0.0;
  double back_end_ms = 0.0;

  /// Whether the front end took the frame (the estimate is then meaningful).
  bool ok() const { return track_status == TrackStatus::kOk; }
};

/// The VIO as a stream: feed the IMU readings in time order, and each stereo pair once the
/// IMU has passed its time (one reading after it lets the preintegration interpolate).
/// Not thread-safe; one instance per camera pair.
class StereoInertialOdometry {
 public:
  /// Throws std::invalid_argument, naming the field, for invalid options or cameras.
  StereoInertialOdometry(const FeatureTrackerOptions& tracker, const SlidingWindowOptions& estimator,
                         const EurocCamera& left, const EurocCamera& right);

  /// Appends an IMU reading; false (and ignored) when not after the previous one or not finite.
  bool addImu(const common::ImuSample& sample) { return estimator_.addImu(sample); }
  /// Tracks the pair taken at t_ns and solves the window; a pair the front end refuses
  /// (wrong size, time not increasing) leaves the state unchanged and says why.
  VioFrameResult addStereoPair(std::int64_t t_ns, const common::GrayImage& left, const common::GrayImage& right);
  /// Number of resets after failures.
  int resetCount() const { return estimator_.resetCount(); }
  /// Forgets everything but the IMU readings (SlidingWindowEstimator::restart) and the
  /// feature tracks: the next pairs initialise afresh.
  void restart();

 private:
  FeatureTracker tracker_;
  SlidingWindowEstimator estimator_;
};

/// A run over a dataset.
struct VioRun {
  std::vector<VioFrameResult> frames;
  int stereo_pairs = 0;      ///< frames with both images
  int unpaired_images = 0;   ///< left or right images without a partner at the same time
  int resets = 0;
};

/// Time per stereo frame over a run (front end plus back end), ms.
struct VioTimings {
  double mean_ms = 0.0;
  double p50_ms = 0.0;
  double p99_ms = 0.0;
  double front_end_mean_ms = 0.0;
  double back_end_mean_ms = 0.0;
};

/// The estimator's options for `dataset`: options.estimator, with the dataset's IMU
/// densities (white noise inflated) when options.imu_noise_from_dataset.
SlidingWindowOptions estimatorOptionsFor(const VioOptions& options, const EurocDataset& dataset);
/// The same for an IMU described as in imu0/sensor.yaml (the simulated rig's, in the loop).
SlidingWindowOptions estimatorOptionsFor(const VioOptions& options, const EurocImu& imu);

/// The poses of the frames the estimator tracked, in time order.
std::vector<StampedPose> estimatedTrajectory(const VioRun& run);

/// The dataset's ground truth as poses (empty when it has none).
std::vector<StampedPose> groundTruthTrajectory(const EurocDataset& dataset);

/// Mean, p50 and p99 (nearest rank) of the per-frame times; zeros for an empty run.
VioTimings summarizeTimings(const VioRun& run);

/// Runs StereoInertialOdometry over `dataset` (cameras 0 and 1 as left and right). `on_frame`, when set,
/// sees every result as it is produced. Throws std::invalid_argument for invalid options,
/// common::InputError for unreadable images or a dataset without two cameras.
VioRun runVio(const EurocDataset& dataset, const VioOptions& options,
              const std::function<void(const VioFrameResult&)>& on_frame = {});

}  // namespace quadtrack::vio
