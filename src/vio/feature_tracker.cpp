#include "vio/feature_tracker.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <unordered_map>
#include <utility>

#include <fmt/format.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "common/rotation.hpp"
#include "common/validation.hpp"

namespace quadtrack::vio {
namespace {

using common::reportInvalid;

// The 8-point minimum of the fundamental matrix; with fewer tracks RANSAC cannot run and
// every track is kept.
constexpr std::size_t kMinRansacPoints = 8;

bool positiveFinite(double value) { return std::isfinite(value) && value > 0.0; }
bool insideOpenUnitInterval(double value) { return value > 0.0 && value < 1.0; }

cv::Point2f toCv(const Eigen::Vector2d& uv_px) { return {static_cast<float>(uv_px.x()), static_cast<float>(uv_px.y())}; }
Eigen::Vector2d toEigen(const cv::Point2f& uv_px) { return {uv_px.x, uv_px.y}; }

// A view of the image's pixels: OpenCV only reads them, so the const_cast is safe.
cv::Mat wrap(const common::GrayImage& image) {
  return cv::Mat(image.height, image.width, CV_8UC1, const_cast<std::uint8_t*>(image.data()));
}

TrackStatus checkImage(const common::GrayImage& image, const EurocCamera& camera, const char* side,
                       std::string* message) {
  if (image.empty()) {
    *message = fmt::format("{} image is empty", side);
    return TrackStatus::kEmptyImage;
  }
  const bool consistent = image.pixels.size() == static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height);
  if (!consistent || image.width != camera.width || image.height != camera.height) {
    *message = fmt::format("{} image is {}×{} ({} pixels), camera {} is {}×{}", side, image.width, image.height,
                           image.pixels.size(), camera.name, camera.width, camera.height);
    return TrackStatus::kWrongImageSize;
  }
  return TrackStatus::kOk;
}

void buildPyramid(const cv::Mat& image, int levels, const FeatureTrackerOptions& options, std::vector<cv::Mat>* pyramid) {
  // Derivatives are stored so that every KLT call from this image reuses them; the input
  // is copied (tryReuseInputImage = false) because the caller's pixels do not outlive track().
  cv::buildOpticalFlowPyramid(image, *pyramid, cv::Size(options.klt_window_px, options.klt_window_px),
                              levels, true, cv::BORDER_REFLECT_101, cv::BORDER_CONSTANT, false);
}

// The right image scaled to the left one's mean grey level: KLT minimises the sum of
// squared differences and fails on weak texture under a global gain difference.
void equaliseMeanBrightness(const cv::Mat& image, const cv::Mat& reference, cv::Mat* equalised) {
  const double mean = cv::mean(image)[0];
  const double gain = mean > 1.0 ? cv::mean(reference)[0] / mean : 1.0;  // a black image stays as it is
  image.convertTo(*equalised, CV_8U, gain);
}

enum class KltOutcome { kFound, kLost, kBackTrackFailed };

// Tracks uv_from_px from pyramid `from` into pyramid `to`, starting at uv_to_px (replaced by
// the result), then back again from the result: a point whose back-tracked position misses
// its start by more than max_back_track_error_px drifted onto another patch.
std::vector<KltOutcome> trackForwardBackward(const std::vector<cv::Mat>& from, const std::vector<cv::Mat>& to,
                                             const std::vector<cv::Point2f>& uv_from_px,
                                             std::vector<cv::Point2f>* uv_to_px, int pyramid_levels,
                                             const FeatureTrackerOptions& options) {
  const cv::Size window(options.klt_window_px, options.klt_window_px);
  const cv::TermCriteria criteria(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, options.klt_max_iterations,
                                  options.klt_epsilon_px);
  std::vector<unsigned char> forward_found;
  std::vector<unsigned char> backward_found;
  std::vector<float> errors;
  cv::calcOpticalFlowPyrLK(from, to, uv_from_px, *uv_to_px, forward_found, errors, window, pyramid_levels,
                           criteria, cv::OPTFLOW_USE_INITIAL_FLOW);
  std::vector<cv::Point2f> uv_back_px = uv_from_px;  // the start is the best guess for the way back
  cv::calcOpticalFlowPyrLK(to, from, *uv_to_px, uv_back_px, backward_found, errors, window, pyramid_levels,
                           criteria, cv::OPTFLOW_USE_INITIAL_FLOW);
  std::vector<KltOutcome> outcomes(uv_from_px.size(), KltOutcome::kFound);
  const double max_error_sq = options.max_back_track_error_px * options.max_back_track_error_px;
  for (std::size_t i = 0; i < uv_from_px.size(); ++i) {
    const cv::Point2f miss = uv_back_px[i] - uv_from_px[i];
    if (forward_found[i] == 0) {
      outcomes[i] = KltOutcome::kLost;
    } else if (backward_found[i] == 0 || !(miss.dot(miss) <= max_error_sq)) {
      outcomes[i] = KltOutcome::kBackTrackFailed;
    }
  }
  return outcomes;
}

}  // namespace

const char* toString(TrackStatus status) {
  switch (status) {
    case TrackStatus::kOk: return "ok";
    case TrackStatus::kEmptyImage: return "empty_image";
    case TrackStatus::kWrongImageSize: return "wrong_image_size";
    case TrackStatus::kNonIncreasingTime: return "non_increasing_time";
  }
  return "unknown";
}

bool FeatureTrackerOptions::isValid(std::string* error) const {
  if (max_features < 1) return reportInvalid(error, "max_features must be >= 1");
  if (!(std::isfinite(min_distance_px) && min_distance_px >= 0.0)) return reportInvalid(error, "min_distance_px must be finite and >= 0");
  if (!insideOpenUnitInterval(quality_level)) return reportInvalid(error, "quality_level must be in (0, 1)");
  if (klt_window_px < 5) return reportInvalid(error, "klt_window_px must be >= 5");
  if (pyramid_levels < 0 || pyramid_levels > 8) return reportInvalid(error, "pyramid_levels must be in 0..8");
  if (stereo_pyramid_levels < 0 || stereo_pyramid_levels > pyramid_levels) {
    return reportInvalid(error, "stereo_pyramid_levels must be in 0..pyramid_levels");
  }
  if (klt_max_iterations < 1) return reportInvalid(error, "klt_max_iterations must be >= 1");
  if (!positiveFinite(klt_epsilon_px)) return reportInvalid(error, "klt_epsilon_px must be finite and > 0");
  if (!positiveFinite(max_back_track_error_px)) return reportInvalid(error, "max_back_track_error_px must be finite and > 0");
  if (!positiveFinite(ransac_threshold_px)) return reportInvalid(error, "ransac_threshold_px must be finite and > 0");
  if (!insideOpenUnitInterval(ransac_confidence)) return reportInvalid(error, "ransac_confidence must be in (0, 1)");
  if (!positiveFinite(max_stereo_epipolar_error_px)) {
    return reportInvalid(error, "max_stereo_epipolar_error_px must be finite and > 0");
  }
  if (border_px < 0) return reportInvalid(error, "border_px must be >= 0");
  return true;
}

struct FeatureTracker::TemporalTracks {
  std::vector<TrackedFeature> current;           ///< the tracked features, in the current frame
  std::vector<Eigen::Vector2d> xy_previous_norm; ///< the same features in the previous frame
};

FeatureTracker::FeatureTracker(const FeatureTrackerOptions& options, const EurocCamera& left, const EurocCamera& right)
    : options_(options), left_(left), right_(right) {
  std::string error;
  if (!options_.isValid(&error)) throw std::invalid_argument("feature tracker: " + error);
  if (!left_.isValid(&error)) throw std::invalid_argument("left camera: " + error);
  if (!right_.isValid(&error)) throw std::invalid_argument("right camera: " + error);
  for (const EurocCamera* camera : {&left_, &right_}) {
    if (2 * options_.border_px >= std::min(camera->width, camera->height)) {
      throw std::invalid_argument(fmt::format("feature tracker: border_px {} leaves no pixel of camera {} ({}×{})",
                                              options_.border_px, camera->name, camera->width, camera->height));
    }
  }
  T_left_right_ = left_.T_body_cam.inverse() * right_.T_body_cam;
  T_right_left_ = T_left_right_.inverse();
  E_right_left_ = common::skew(T_right_left_.translation()) * T_right_left_.linear();
}

void FeatureTracker::reset() {
  features_.clear();
  last_t_ns_.reset();
  stereo_inverse_depth_prior_per_m_ = 0.0;
}

TrackResult FeatureTracker::track(std::int64_t t_ns, const common::GrayImage& left, const common::GrayImage& right) {
  TrackResult result;
  result.status = checkImage(left, left_, "left", &result.message);
  if (!result.ok()) return result;
  result.status = checkImage(right, right_, "right", &result.message);
  if (!result.ok()) return result;
  if (last_t_ns_ && t_ns <= *last_t_ns_) {
    result.status = TrackStatus::kNonIncreasingTime;
    result.message = fmt::format("t_ns {} is not after the previous frame's {}", t_ns, *last_t_ns_);
    return result;
  }
  const cv::Mat left_image = wrap(left);
  std::swap(previous_left_pyramid_, left_pyramid_);  // the old buffers are rebuilt in place
  buildPyramid(left_image, options_.pyramid_levels, options_, &left_pyramid_);
  equaliseMeanBrightness(wrap(right), left_image, &right_equalised_);
  buildPyramid(right_equalised_, options_.stereo_pyramid_levels, options_, &right_pyramid_);

  FrontEndStats stats;
  TemporalTracks tracks = trackTemporal(&stats);
  rejectByRansac(&tracks, &stats);
  std::vector<TrackedFeature> features = std::move(tracks.current);
  stats.tracked = static_cast<int>(features.size());
  detectNewCorners(left_image, &features, &stats);
  matchStereo(&features, &stats);
  if (last_t_ns_) setVelocities(features_, 1e-9 * static_cast<double>(t_ns - *last_t_ns_), &features);

  features_ = features;
  last_t_ns_ = t_ns;
  result.frame = TrackedFrame{t_ns, std::move(features), stats};
  return result;
}

void FeatureTracker::setVelocities(const std::vector<TrackedFeature>& previous, double dt_s,
                                   std::vector<TrackedFeature>* features) {
  std::unordered_map<std::int64_t, const TrackedFeature*> previous_by_id;
  for (const TrackedFeature& feature : previous) previous_by_id.emplace(feature.id, &feature);
  for (TrackedFeature& feature : *features) {
    const auto before = previous_by_id.find(feature.id);
    if (before == previous_by_id.end()) continue;  // new: no motion known
    feature.velocity_left_norm_s = (feature.xy_left_norm - before->second->xy_left_norm) / dt_s;
    const bool both_right = feature.has_right && before->second->has_right;
    feature.velocity_right_norm_s =
        both_right ? Eigen::Vector2d((feature.xy_right_norm - before->second->xy_right_norm) / dt_s)
                   : feature.velocity_left_norm_s;
  }
}

FeatureTracker::TemporalTracks FeatureTracker::trackTemporal(FrontEndStats* stats) const {
  TemporalTracks tracks;
  if (features_.empty() || previous_left_pyramid_.empty()) return tracks;
  std::vector<cv::Point2f> uv_previous_px;
  uv_previous_px.reserve(features_.size());
  for (const TrackedFeature& feature : features_) uv_previous_px.push_back(toCv(feature.uv_left_px));
  std::vector<cv::Point2f> uv_current_px = uv_previous_px;  // small motion: start where it was
  const std::vector<KltOutcome> outcomes =
      trackForwardBackward(previous_left_pyramid_, left_pyramid_, uv_previous_px, &uv_current_px, options_.pyramid_levels,
                           options_);
  for (std::size_t i = 0; i < features_.size(); ++i) {
    if (outcomes[i] == KltOutcome::kBackTrackFailed) {
      ++stats->lost_back_track;
      continue;
    }
    const std::optional<Eigen::Vector2d> xy_norm =
        outcomes[i] == KltOutcome::kFound && insideImage(uv_current_px[i], left_)
            ? left_.intrinsics.undistortPixel(toEigen(uv_current_px[i]))
            : std::nullopt;
    if (!xy_norm) {
      ++stats->lost_klt;
      continue;
    }
    TrackedFeature feature;
    feature.id = features_[i].id;
    feature.track_length = features_[i].track_length + 1;
    feature.uv_left_px = toEigen(uv_current_px[i]);
    feature.xy_left_norm = *xy_norm;
    tracks.current.push_back(feature);
    tracks.xy_previous_norm.push_back(features_[i].xy_left_norm);
  }
  return tracks;
}

void FeatureTracker::rejectByRansac(TemporalTracks* tracks, FrontEndStats* stats) const {
  const std::size_t count = tracks->current.size();
  if (count < kMinRansacPoints) return;
  // Undistorted normalised coordinates drawn as an ideal pinhole image with the left
  // camera's focal length: straight epipolar lines, and a threshold in pixels.
  const double focal_px = left_.intrinsics.fx;
  const Eigen::Vector2d centre_px(left_.intrinsics.cx, left_.intrinsics.cy);
  std::vector<cv::Point2f> uv_previous_ideal_px;
  std::vector<cv::Point2f> uv_current_ideal_px;
  uv_previous_ideal_px.reserve(count);
  uv_current_ideal_px.reserve(count);
  for (std::size_t i = 0; i < count; ++i) {
    uv_previous_ideal_px.push_back(toCv(focal_px * tracks->xy_previous_norm[i] + centre_px));
    uv_current_ideal_px.push_back(toCv(focal_px * tracks->current[i].xy_left_norm + centre_px));
  }
  cv::Mat inliers;
  try {
    const cv::Mat F = cv::findFundamentalMat(uv_previous_ideal_px, uv_current_ideal_px, cv::FM_RANSAC,
                                             options_.ransac_threshold_px, options_.ransac_confidence, inliers);
    // No model (degenerate points): keep every track rather than lose them all.
    if (F.empty() || inliers.total() != count) return;
  } catch (const cv::Exception&) {
    return;
  }
  std::size_t kept = 0;
  for (std::size_t i = 0; i < count; ++i) {
    if (inliers.at<unsigned char>(static_cast<int>(i)) == 0) {
      ++stats->rejected_ransac;
      continue;
    }
    tracks->current[kept] = tracks->current[i];
    tracks->xy_previous_norm[kept] = tracks->xy_previous_norm[i];
    ++kept;
  }
  tracks->current.resize(kept);
  tracks->xy_previous_norm.resize(kept);
}

void FeatureTracker::detectNewCorners(const cv::Mat& left_image, std::vector<TrackedFeature>* features,
                                      FrontEndStats* stats) {
  const int wanted = options_.max_features - static_cast<int>(features->size());
  if (wanted <= 0) return;  // goodFeaturesToTrack would return every corner for 0
  // Corners are found on the half-resolution image: the eigenvalue map over the whole
  // image is the front end's most expensive step at full resolution, and KLT tracks a
  // half-resolution corner's patch as well. Pixel i there is pixel 2i here (pyrDown).
  constexpr double kScale = 2.0;
  cv::pyrDown(left_image, detection_image_);
  // New corners only inside the border and away from every kept feature, which keeps the
  // features spread over the image instead of piling onto the most textured patch.
  detection_mask_.create(detection_image_.size(), CV_8UC1);
  detection_mask_.setTo(0);
  const int border = static_cast<int>(std::ceil(options_.border_px / kScale));
  const cv::Rect inside(border, border, detection_image_.cols - 2 * border, detection_image_.rows - 2 * border);
  if (inside.width <= 0 || inside.height <= 0) return;
  detection_mask_(inside).setTo(255);
  const double min_distance = options_.min_distance_px / kScale;
  const int radius = static_cast<int>(std::ceil(min_distance));
  for (const TrackedFeature& feature : *features) {
    const cv::Point centre(cvRound(feature.uv_left_px.x() / kScale), cvRound(feature.uv_left_px.y() / kScale));
    cv::circle(detection_mask_, centre, radius, cv::Scalar(0), cv::FILLED);
  }
  std::vector<cv::Point2f> corners;
  cv::goodFeaturesToTrack(detection_image_, corners, wanted, options_.quality_level, min_distance, detection_mask_);
  for (const cv::Point2f& corner : corners) {
    const Eigen::Vector2d uv_px = kScale * toEigen(corner);
    const std::optional<Eigen::Vector2d> xy_norm = left_.intrinsics.undistortPixel(uv_px);
    if (!xy_norm) continue;
    TrackedFeature feature;
    feature.id = next_id_++;
    feature.track_length = 1;
    feature.uv_left_px = uv_px;
    feature.xy_left_norm = *xy_norm;
    features->push_back(feature);
    ++stats->detected;
  }
}

const TrackedFeature* FeatureTracker::previousFeature(std::int64_t id) const {
  const auto it = std::lower_bound(features_.begin(), features_.end(), id,
                                   [](const TrackedFeature& feature, std::int64_t key) { return feature.id < key; });
  return it != features_.end() && it->id == id ? &*it : nullptr;
}

cv::Point2f FeatureTracker::rightPixelAtInverseDepth(const TrackedFeature& feature, double inverse_depth_per_m) const {
  // p_right / depth = R_right_left·(x_left, 1) + t_right_left / depth.
  const Eigen::Vector3d ray_right = T_right_left_.linear() * feature.xy_left_norm.homogeneous() +
                                    inverse_depth_per_m * T_right_left_.translation();
  return toCv(right_.intrinsics.project(ray_right).value_or(feature.uv_left_px));
}

void FeatureTracker::matchStereo(std::vector<TrackedFeature>* features, FrontEndStats* stats) {
  const std::size_t count = features->size();
  if (count == 0) return;
  // Round 1: from last frame's match moved by the left flow, else at the prior depth.
  std::vector<cv::Point2f> guesses_px(count);
  for (std::size_t i = 0; i < count; ++i) {
    const TrackedFeature& feature = (*features)[i];
    const TrackedFeature* previous = previousFeature(feature.id);
    guesses_px[i] = previous != nullptr && previous->has_right
                        ? toCv(previous->uv_right_px + feature.uv_left_px - previous->uv_left_px)
                        : rightPixelAtInverseDepth(feature, stereo_inverse_depth_prior_per_m_);
  }
  std::vector<std::size_t> all(count);
  for (std::size_t i = 0; i < count; ++i) all[i] = i;
  std::vector<std::optional<StereoMatch>> matches(count);
  matchStereoSubset(*features, all, guesses_px, &matches);
  // Further rounds: the failures again, from the depth of their nearest matched
  // neighbours in the left image (depth varies smoothly over most of the image, so the
  // matches grow from textured regions into ones where the common prior was far off),
  // when that moves their start by more than half a KLT window (nearer starts would
  // converge to the same point).
  constexpr int kRetryRounds = 2;
  for (int round = 0; round < kRetryRounds; ++round) {
    std::vector<std::size_t> retry;
    std::vector<cv::Point2f> retry_guesses_px;
    for (std::size_t i = 0; i < count; ++i) {
      if (matches[i]) continue;
      const std::optional<double> inverse_depth = neighbourInverseDepth(*features, matches, i);
      if (!inverse_depth) continue;
      const cv::Point2f guess_px = rightPixelAtInverseDepth((*features)[i], *inverse_depth);
      const cv::Point2f shift_px = guess_px - guesses_px[i];
      if (std::sqrt(shift_px.dot(shift_px)) <= 0.5 * options_.klt_window_px) continue;
      retry.push_back(i);
      retry_guesses_px.push_back(guess_px);
      guesses_px[i] = guess_px;
    }
    if (retry.empty()) break;
    matchStereoSubset(*features, retry, std::move(retry_guesses_px), &matches);
  }
  if (const std::optional<double> inverse_depth = medianInverseDepth(matches)) {
    stereo_inverse_depth_prior_per_m_ = *inverse_depth;
  }
  for (std::size_t i = 0; i < count; ++i) {
    TrackedFeature& feature = (*features)[i];
    if (!matches[i]) {
      ++stats->stereo_rejected;
      continue;
    }
    feature.has_right = true;
    feature.uv_right_px = matches[i]->uv_right_px;
    feature.xy_right_norm = matches[i]->xy_right_norm;
    ++stats->stereo_matched;
  }
}

void FeatureTracker::matchStereoSubset(const std::vector<TrackedFeature>& features, const std::vector<std::size_t>& subset,
                                       std::vector<cv::Point2f> uv_right_guess_px,
                                       std::vector<std::optional<StereoMatch>>* matches) const {
  if (subset.empty()) return;
  std::vector<cv::Point2f> uv_left_px;
  uv_left_px.reserve(subset.size());
  for (const std::size_t i : subset) uv_left_px.push_back(toCv(features[i].uv_left_px));
  const std::vector<KltOutcome> outcomes = trackForwardBackward(left_pyramid_, right_pyramid_, uv_left_px, &uv_right_guess_px,
                                                                options_.stereo_pyramid_levels, options_);
  for (std::size_t k = 0; k < subset.size(); ++k) {
    if (outcomes[k] != KltOutcome::kFound) continue;
    (*matches)[subset[k]] = checkStereoMatch(features[subset[k]], uv_right_guess_px[k]);
  }
}

std::optional<FeatureTracker::StereoMatch> FeatureTracker::checkStereoMatch(const TrackedFeature& feature,
                                                                          const cv::Point2f& uv_right_px) const {
  if (!insideImage(uv_right_px, right_)) return std::nullopt;
  const std::optional<Eigen::Vector2d> xy_right_norm = right_.intrinsics.undistortPixel(toEigen(uv_right_px));
  if (!xy_right_norm) return std::nullopt;
  const double focal_px = right_.intrinsics.fx;
  // Distance of the right point to the epipolar line E·x_left, in right-camera pixels.
  const Eigen::Vector3d line = E_right_left_ * feature.xy_left_norm.homogeneous();
  const double line_norm = line.head<2>().norm();
  if (!(line_norm > 0.0)) return std::nullopt;
  const double epipolar_error_px = focal_px * std::abs(xy_right_norm->homogeneous().dot(line)) / line_norm;
  if (!(epipolar_error_px <= options_.max_stereo_epipolar_error_px)) return std::nullopt;
  // Signed disparity from the point at infinity a = R·x_left: as the inverse depth grows
  // from 0 the match moves along t.xy·a.z − a.xy·t.z, and a match on the other side would
  // be behind the cameras. Noise may put a far point slightly negative: allow the same
  // tolerance as across the line.
  const Eigen::Vector3d a = T_right_left_.linear() * feature.xy_left_norm.homogeneous();
  if (!(a.z() > 0.0)) return std::nullopt;
  const Eigen::Vector3d t = T_right_left_.translation();
  const Eigen::Vector2d towards_near = t.head<2>() * a.z() - a.head<2>() * t.z();
  const double towards_near_norm = towards_near.norm();
  if (!(towards_near_norm > 0.0)) return std::nullopt;  // baseline along the ray: no disparity
  const Eigen::Vector2d offset_norm = *xy_right_norm - a.head<2>() / a.z();
  const double disparity_px = focal_px * offset_norm.dot(towards_near) / towards_near_norm;
  if (!(disparity_px >= -options_.max_stereo_epipolar_error_px)) return std::nullopt;
  // To first order the offset is inverse_depth · towards_near / a.z².
  const double inverse_depth_per_m = std::max(0.0, offset_norm.dot(towards_near) * a.z() * a.z() /
                                                       (towards_near_norm * towards_near_norm));
  return StereoMatch{toEigen(uv_right_px), *xy_right_norm, inverse_depth_per_m};
}

std::optional<double> FeatureTracker::neighbourInverseDepth(const std::vector<TrackedFeature>& features,
                                                            const std::vector<std::optional<StereoMatch>>& matches,
                                                            std::size_t index) {
  constexpr std::size_t kNeighbours = 3;
  std::vector<std::pair<double, double>> distance_sq_and_inverse_depth;
  for (std::size_t j = 0; j < features.size(); ++j) {
    if (!matches[j]) continue;
    distance_sq_and_inverse_depth.emplace_back((features[j].uv_left_px - features[index].uv_left_px).squaredNorm(),
                                               matches[j]->inverse_depth_per_m);
  }
  if (distance_sq_and_inverse_depth.size() < kNeighbours) return std::nullopt;
  std::partial_sort(distance_sq_and_inverse_depth.begin(),
                    distance_sq_and_inverse_depth.begin() + static_cast<std::ptrdiff_t>(kNeighbours),
                    distance_sq_and_inverse_depth.end());
  std::array<double, kNeighbours> inverse_depths_per_m;
  for (std::size_t k = 0; k < kNeighbours; ++k) inverse_depths_per_m[k] = distance_sq_and_inverse_depth[k].second;
  std::sort(inverse_depths_per_m.begin(), inverse_depths_per_m.end());
  return inverse_depths_per_m[kNeighbours / 2];
}

std::optional<double> FeatureTracker::medianInverseDepth(const std::vector<std::optional<StereoMatch>>& matches) {
  std::vector<double> inverse_depths_per_m;
  for (const std::optional<StereoMatch>& match : matches) {
    if (match) inverse_depths_per_m.push_back(match->inverse_depth_per_m);
  }
  // Fewer matches say little about the scene's depth.
  constexpr std::size_t kMinMatchesForPrior = 5;
  if (inverse_depths_per_m.size() < kMinMatchesForPrior) return std::nullopt;
  const auto middle = inverse_depths_per_m.begin() + static_cast<std::ptrdiff_t>(inverse_depths_per_m.size() / 2);
  std::nth_element(inverse_depths_per_m.begin(), middle, inverse_depths_per_m.end());
  return *middle;
}

bool FeatureTracker::insideImage(const cv::Point2f& uv_px, const EurocCamera& camera) const {
  const float border = static_cast<float>(options_.border_px);
  return uv_px.x >= border && uv_px.y >= border && uv_px.x <= static_cast<float>(camera.width - 1) - border &&
         uv_px.y <= static_cast<float>(camera.height - 1) - border;
}

}  // namespace quadtrack::vio
