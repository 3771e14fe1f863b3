#pragma once
// The VIO front end: a stereo KLT feature tracker on OpenCV. Per stereo frame it
//  1. tracks the previous left features into the current left image (pyramidal KLT) and
//     drops those whose back-tracked point misses its start (forward-backward check);
//  2. rejects the tracks inconsistent with one rigid motion: RANSAC on the fundamental
//     matrix of the undistorted normalised coordinates (scaled by a nominal focal length,
//     so that the threshold is in pixels and distortion does not bend the epipolar lines);
//  3. tops the features up to max_features with Shi-Tomasi corners (found on the
//     half-resolution image), only farther than min_distance_px from every feature kept;
//  4. matches every feature into the right image by KLT, back-tracked to the left, and
//     keeps the matches consistent with the calibrated pair: the undistorted right point
//     within max_stereo_epipolar_error_px of the epipolar line of E = [t]x R (T_right_left
//     known), and not beyond the infinite-depth point (which would put it behind the
//     cameras). The right image is first scaled to the left one's mean grey level (the
//     EuRoC right camera is ~17 % darker and KLT assumes equal brightness), and the search
//     starts where the match is expected: at last frame's match moved by the left flow, or
//     on the epipolar line at last frame's median inverse depth; up to two more rounds
//     retry the failures from the depth of their nearest matched neighbours.
// Bad input is reported in the result, never thrown: track() runs in the estimator's loop.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <opencv2/core/mat.hpp>

#include "common/gray_image.hpp"
#include "vio/euroc_dataset.hpp"

namespace quadtrack::vio {

/// The tracker's settings.
struct FeatureTrackerOptions {
  int max_features = 150;                    ///< features per frame; new corners top up to it
  double min_distance_px = 25.0;             ///< between corners, and from new corners to tracks
  double quality_level = 0.0015;             ///< corner min-eigenvalue relative to the best, (0, 1)
  int klt_window_px = 21;                    ///< side of the square KLT window, >= 5
  int pyramid_levels = 3;                    ///< temporal KLT pyramid levels above the full image, 0..8
  /// Stereo KLT pyramid levels, 0..pyramid_levels: fewer than temporally, since the search
  /// starts near the match and coarse levels see the occluders near the camera differently.
  int stereo_pyramid_levels = 1;
  int klt_max_iterations = 30;               ///< per pyramid level, >= 1
  double klt_epsilon_px = 0.01;              ///< KLT stops when the update is smaller, > 0
  double max_back_track_error_px = 0.5;      ///< forward-backward distance kept, > 0
  double ransac_threshold_px = 1.0;          ///< distance to the epipolar line, px, > 0
  double ransac_confidence = 0.99;           ///< RANSAC's success probability, (0, 1)
  double max_stereo_epipolar_error_px = 1.5; ///< right point to epipolar line, px, > 0
  /// Features closer to the image edge are dropped and none are detected there, >= 0: a KLT
  /// window reaching past the edge sees extrapolated pixels and its result is biased.
  int border_px = 10;

  /// False, with a message naming the option, for a value out of range.
  bool isValid(std::string* error) const;
};

/// One feature in one stereo frame.
struct TrackedFeature {
  std::int64_t id = -1;  ///< persistent, increasing in order of detection
  int track_length = 0;  ///< frames the feature has been seen in, this one included (1 when new)
  Eigen::Vector2d uv_left_px = Eigen::Vector2d::Zero();
  Eigen::Vector2d xy_left_norm = Eigen::Vector2d::Zero();  ///< undistorted (x/z, y/z), left camera
  bool has_right = false;                                  ///< the stereo match succeeded
  Eigen::Vector2d uv_right_px = Eigen::Vector2d::Zero();   ///< when has_right
  Eigen::Vector2d xy_right_norm = Eigen::Vector2d::Zero(); ///< undistorted, right camera; when has_right
  /// Image-plane velocities (normalised units per s) since the previous frame, for moving an
  /// observation by a camera-IMU time offset; 0 for a new feature. The right one is the
  /// left one where the previous frame had no right match.
  Eigen::Vector2d velocity_left_norm_s = Eigen::Vector2d::Zero();
  Eigen::Vector2d velocity_right_norm_s = Eigen::Vector2d::Zero();
};

/// What happened to the features in one frame.
struct FrontEndStats {
  int tracked = 0;          ///< features carried over from the previous frame, after all checks
  int lost_klt = 0;         ///< temporal KLT did not converge, left the image or undistortion failed
  int lost_back_track = 0;  ///< temporal forward-backward check failed
  int rejected_ransac = 0;  ///< outliers of the fundamental-matrix RANSAC
  int detected = 0;         ///< new corners
  int stereo_matched = 0;   ///< features with a right match
  int stereo_rejected = 0;  ///< right match failed: KLT, back-track, epipolar or depth check
};

/// The front end's output for one stereo frame (a plain value).
struct TrackedFrame {
  std::int64_t t_ns = 0;
  std::vector<TrackedFeature> features;  ///< carried-over features first, then new ones
  FrontEndStats stats;
};

/// Outcome of one track() call.
enum class TrackStatus {
  kOk,
  kEmptyImage,        ///< the left or right image holds no pixel
  kWrongImageSize,    ///< an image differs from its camera's width × height
  kNonIncreasingTime, ///< t_ns not after the previous frame's
};

/// Stable lower-case name of a status ("ok", "empty_image", ...).
const char* toString(TrackStatus status);

/// A tracked frame, or why there is none (the tracker's state is then unchanged).
struct TrackResult {
  TrackStatus status = TrackStatus::kEmptyImage;
  std::string message;  ///< why not ok
  TrackedFrame frame;   ///< meaningful when ok()

  bool ok() const { return status == TrackStatus::kOk; }
};

/// Tracks features over a stereo image stream; not thread-safe, one instance per stream.
class FeatureTracker {
 public:
  /// Throws std::invalid_argument, with the isValid() message, for bad options or cameras
  /// (a configuration error, found once at start-up).
  FeatureTracker(const FeatureTrackerOptions& options, const EurocCamera& left, const EurocCamera& right);

  /// Processes the stereo pair taken at t_ns (images as the cameras' width × height).
  TrackResult track(std::int64_t t_ns, const common::GrayImage& left, const common::GrayImage& right);

  /// Forgets the features and the previous frame (ids keep increasing, never reused).
  void reset();

  const FeatureTrackerOptions& options() const { return options_; }
  /// The right camera in the left camera frame: T_body_left⁻¹ · T_body_right.
  const Eigen::Isometry3d& T_left_right() const { return T_left_right_; }

 private:
  struct TemporalTracks;

  /// A right match that passed the checks.
  struct StereoMatch {
    Eigen::Vector2d uv_right_px = Eigen::Vector2d::Zero();
    Eigen::Vector2d xy_right_norm = Eigen::Vector2d::Zero();
    double inverse_depth_per_m = 0.0;  ///< from the disparity; for the next search's prior
  };

  TemporalTracks trackTemporal(FrontEndStats* stats) const;
  /// Sets the velocities of the features that `previous` (dt_s earlier) also holds.
  static void setVelocities(const std::vector<TrackedFeature>& previous, double dt_s,
                            std::vector<TrackedFeature>* features);
  void rejectByRansac(TemporalTracks* tracks, FrontEndStats* stats) const;
  void detectNewCorners(const cv::Mat& left_image, std::vector<TrackedFeature>* features, FrontEndStats* stats);
  void matchStereo(std::vector<TrackedFeature>* features, FrontEndStats* stats);
  void matchStereoSubset(const std::vector<TrackedFeature>& features, const std::vector<std::size_t>& subset,
                         std::vector<cv::Point2f> uv_right_guess_px, std::vector<std::optional<StereoMatch>>* matches) const;
  std::optional<StereoMatch> checkStereoMatch(const TrackedFeature& feature, const cv::Point2f& uv_right_px) const;
  static std::optional<double> neighbourInverseDepth(const std::vector<TrackedFeature>& features,
                                                     const std::vector<std::optional<StereoMatch>>& matches,
                                                     std::size_t index);
  static std::optional<double> medianInverseDepth(const std::vector<std::optional<StereoMatch>>& matches);
  cv::Point2f rightPixelAtInverseDepth(const TrackedFeature& feature, double inverse_depth_per_m) const;
  const TrackedFeature* previousFeature(std::int64_t id) const;
  bool insideImage(const cv::Point2f& uv_px, const EurocCamera& camera) const;

  FeatureTrackerOptions options_;
  EurocCamera left_;
  EurocCamera right_;
  Eigen::Isometry3d T_left_right_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_right_left_ = Eigen::Isometry3d::Identity();
  Eigen::Matrix3d E_right_left_ = Eigen::Matrix3d::Zero();  ///< x_rightᵀ·E·x_left = 0

  std::optional<std::int64_t> last_t_ns_;
  std::int64_t next_id_ = 0;
  std::vector<TrackedFeature> features_;  ///< of the previous frame, in increasing id order
  double stereo_inverse_depth_prior_per_m_ = 0.0;  ///< median of the last matches; 0: infinity
  // Image pyramids (with derivatives) reused across frames to avoid reallocating them.
  std::vector<cv::Mat> previous_left_pyramid_;
  std::vector<cv::Mat> left_pyramid_;
  std::vector<cv::Mat> right_pyramid_;
  cv::Mat right_equalised_;  ///< the right image at the left one's mean grey level
  cv::Mat detection_image_;  ///< the left image at half resolution
  cv::Mat detection_mask_;
};

}  // namespace quadtrack::vio
