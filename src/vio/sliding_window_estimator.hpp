#pragma once
// The VIO back end: a sliding window of keyframes with the state of eq. (4) (pose, velocity,
// biases) and landmarks as inverse depths in their host keyframe, solved with Ceres for the
// cost of eq. (5): the marginalization prior, the inertial residuals of eq. (6) and the
// Huber-robustified stereo reprojection residuals of eq. (7).
//
// Window policy (as VINS-Fusion's): every new frame joins the window and is solved. If it
// moved enough from the last keyframe (parallax, lost tracks or time), it becomes a keyframe:
// it hosts new stereo landmarks, and when the window holds more than window_size keyframes
// the oldest is marginalised into the prior. Otherwise it stays as the window's tentative
// newest frame and is dropped when the next frame arrives, its IMU readings going to the
// next frame's preintegration; so the prior only ever involves keyframes.

#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include <ceres/loss_function.h>

#include "common/imu_sample.hpp"
#include "vio/euroc_dataset.hpp"
#include "vio/feature_tracker.hpp"
#include "vio/imu_preintegration.hpp"
#include "vio/marginalization.hpp"
#include "vio/pose_manifold.hpp"
#include "vio/stationary_initializer.hpp"
#include "vio/stereo_inertial_initializer.hpp"

namespace quadtrack::vio {

/// The back end's settings.
struct SlidingWindowOptions {
  int window_size = 10;                      ///< keyframes kept, >= 2
  double pixel_sigma_px = 1.0;               ///< corner noise, px (> 0)
  double huber_threshold = 1.0;              ///< Huber's threshold on the whitened reprojection error, σ (> 0)
  int max_iterations = 3;                    ///< Levenberg-Marquardt iterations per frame, >= 1
  double max_solver_time_s = 0.05;           ///< per frame (> 0)
  int num_threads = 1;                       ///< Ceres threads, >= 1
  double keyframe_parallax_px = 10.0;        ///< mean feature motion since the last keyframe, px
  double max_keyframe_interval_s = 0.5;      ///< a keyframe at least this often (keeps preintegrations short)
  double min_keyframe_tracked_ratio = 0.6;   ///< a keyframe when fewer of the last keyframe's landmarks are seen
  double min_depth_m = 0.1;                  ///< landmarks nearer are dropped
  double max_depth_m = 60.0;                 ///< farther stereo points are not made landmarks
  /// Also use the right camera's observations in frames other than the landmark's host
  /// (the host's right observation is always used: it measures the depth). Off by default:
  /// on the simulated 20 s flight it costs 40 % more time for no better ATE (0.99 against
  /// 0.90 cm).
  bool use_right_camera_in_other_frames = false;
  double outlier_threshold = 3.0;            ///< observations with a whitened error above this are removed, σ
  /// Estimate online how late the frames' stamps are against the IMU beyond what they were
  /// corrected by (VINS-Mono's temporal calibration: every observation moved along its image
  /// velocity by the estimated correction δt, one parameter of the window).
  bool estimate_time_offset = false;
  double max_time_offset_correction_s = 0.05;  ///< |δt| bound, > 0
  double gravity_m_s2 = 9.81;                ///< |g|; the world z axis points up
  ImuNoise imu_noise;                        ///< continuous-time densities (imu0/sensor.yaml)
  StationaryInitializerOptions initializer;  ///< for a start at rest
  StereoInertialInitializerOptions moving_initializer;  ///< for a start in motion
  // Failure detection: beyond these the window is reset.
  int min_tracked_landmarks = 10;            ///< landmarks seen in the new frame
  /// A restart from the last good state (after a reset) waits for a frame with this many
  /// stereo features that the front end has tracked over its last 3 frames: restarted on
  /// features that do not last (new corners every frame, 0.3 m in front of a wall, in issue
  /// 23's fault campaign), a window reset again a frame later, 123 times in a row, each
  /// restart another step of dead reckoning.
  int min_restart_landmarks = 20;
  double max_gyro_bias_rad_s = 0.2;
  double max_accel_bias_m_s2 = 2.0;
  double max_speed_m_s = 20.0;
  double max_prediction_jump_m = 0.5;        ///< solved position minus IMU prediction, per frame

  /// False, with the reason naming the field, for a value out of range.
  bool isValid(std::string* error) const;
};

/// Where the estimator is.
enum class EstimatorStatus {
  kInitializing,  ///< waiting for a stationary start (no state yet)
  kTracking,      ///< the state is estimated
  kReset,         ///< failure detected in this frame: the window was cleared and restarts
};

/// Stable lower-case name of a status ("initializing", "tracking", "reset").
const char* toString(EstimatorStatus status);

/// The estimate after one frame.
struct EstimatorOutput {
  std::int64_t t_ns = 0;
  EstimatorStatus status = EstimatorStatus::kInitializing;
  std::string message;            ///< why initializing or reset
  NavState state;                 ///< meaningful when tracking
  bool keyframe = false;          ///< the frame became a keyframe
  int keyframes = 0;              ///< in the window
  int landmarks = 0;              ///< in the window's problem
  int tracked_landmarks = 0;      ///< landmarks seen in this frame
  int solver_iterations = 0;
  /// The estimated time-offset correction δt (s): the images were taken δt before their
  /// stamps say; 0 unless options.estimate_time_offset.
  double time_offset_correction_s = 0.0;
};

/// The sliding-window estimator; feed IMU samples in time order and each frame once the
/// IMU has reached its time. Not thread-safe.
class SlidingWindowEstimator {
 public:
  /// Throws std::invalid_argument with the isValid() message for bad options or cameras.
  SlidingWindowEstimator(const SlidingWindowOptions& options, const EurocCamera& left, const EurocCamera& right);
  ~SlidingWindowEstimator();
  SlidingWindowEstimator(const SlidingWindowEstimator&) = delete;
  SlidingWindowEstimator& operator=(const SlidingWindowEstimator&) = delete;

  /// Appends an IMU reading; false (and ignored) when not after the previous one or not finite.
  bool addImu(const common::ImuSample& sample);
  /// Processes a tracked stereo frame (from FeatureTracker) taken at frame.t_ns.
  EstimatorOutput addFrame(const TrackedFrame& frame);

  /// Clears the window; the next frame initialises again (from the last good state if any).
  void reset();
  /// Clears the window and forgets the last good state: the next frames initialise from
  /// the images and the IMU alone, as at a start (at rest or moving). The IMU readings are kept.
  void restart();
  /// Number of resets after failures.
  int resetCount() const { return reset_count_; }
  const SlidingWindowOptions& options() const { return options_; }

 private:
  struct Observation;
  struct Frame;
  struct Landmark;
  struct Problem;
  struct Term;

  EstimatorOutput initialize(const TrackedFrame& tracked);
  /// Whether the images show a stationary start: at rest for the initializer's window,
  /// still waiting, or moving; with a message for the latter two.
  enum class RestState { kAtRest, kWaiting, kMoving };
  RestState checkRest(const TrackedFrame& tracked, std::string* message);
  std::unique_ptr<Frame> makeFrame(const TrackedFrame& tracked) const;
  std::unique_ptr<ImuPreintegration> preintegrateSince(const Frame& from, std::int64_t t_ns) const;
  NavState predict(const Frame& from, const ImuPreintegration& preintegration) const;
  void addLandmarksHostedBy(Frame* frame);
  // The inverse depth of a stereo observation in the landmarks' depth range.
  std::optional<double> stereoInverseDepth(const Eigen::Vector2d& xy_left, const Eigen::Vector2d& xy_right) const;
  // The frame's stereo features tracked over kRestartTrackLength frames (a restart's landmarks).
  int restartableLandmarks(const TrackedFrame& tracked) const;
  static constexpr int kRestartTrackLength = 3;
  std::vector<Term> visualTerms(std::int64_t id, Landmark* landmark);
  std::unique_ptr<Problem> buildProblem();
  int solve(Problem* problem);
  void removeOutliers();
  bool isKeyframe(const Frame& frame) const;
  bool marginalizeOldest(std::string* error);
  std::optional<std::string> detectFailure(const Frame& frame, const NavState& predicted, int tracked) const;
  int trackedLandmarks(const Frame& frame) const;
  void trimImuBuffer();
  Frame* lastKeyframe() const;

  SlidingWindowOptions options_;
  EurocCamera left_;
  EurocCamera right_;
  PoseManifold pose_manifold_;
  std::unique_ptr<ceres::LossFunction> huber_;
  std::vector<common::ImuSample> imu_;
  std::deque<std::unique_ptr<Frame>> frames_;  ///< oldest first; all keyframes but maybe the newest
  std::map<std::int64_t, Landmark> landmarks_;  ///< by feature id
  std::shared_ptr<const MarginalizationPrior> prior_;
  const Frame* gauge_frame_ = nullptr;  ///< the frame whose position and yaw are anchored
  struct Outlier {
    std::int64_t landmark_id;
    Frame* frame;
    bool right_camera;
  };
  std::vector<Outlier> outliers_;  ///< found by the last solve, removed by removeOutliers()
  std::optional<TrackedFrame> rest_anchor_;  ///< first frame of the current stationary check
  std::deque<TrackedFrame> init_frames_;     ///< the latest frames, for a moving start
  std::optional<NavState> last_good_state_;
  std::int64_t last_good_t_ns_ = 0;
  int reset_count_ = 0;
  /// δt of EstimatorOutput, a parameter block of the window's problem; a calibration, so it
  /// survives resets.
  double time_offset_correction_s_ = 0.0;
};

}  // namespace quadtrack::vio
