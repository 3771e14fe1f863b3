#include "target/tag_pose.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <fmt/format.h>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>

#include "common/validation.hpp"

namespace quadtrack::target {
namespace {

struct Candidate {
  Eigen::Isometry3d T_cam_tag = Eigen::Isometry3d::Identity();
  double rms_px = INFINITY;
};

Eigen::Isometry3d fromRodrigues(const cv::Mat& rvec, const cv::Mat& tvec) {
  cv::Mat R_cv;
  cv::Rodrigues(rvec, R_cv);
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  cv::cv2eigen(R_cv, R);
  cv::cv2eigen(tvec, t);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = t;
  return T;
}

// RMS distance between the detected corners and those projected with the full camera
// model (distortion included); infinity when a corner falls behind the camera.
double reprojectionRms(const Eigen::Isometry3d& T_cam_tag, const std::array<Eigen::Vector3d, 4>& corners_tag,
                       const std::array<Eigen::Vector2d, 4>& corners_px, const common::PinholeCamera& camera) {
  double sum = 0.0;
  for (std::size_t k = 0; k < 4; ++k) {
    const std::optional<Eigen::Vector2d> uv = camera.project(T_cam_tag * corners_tag[k]);
    if (!uv) return INFINITY;
    sum += (*uv - corners_px[k]).squaredNorm();
  }
  return std::sqrt(sum / 4.0);
}

TagPose fail(TagPoseStatus status, std::string message) {
  TagPose pose;
  pose.status = status;
  pose.message = std::move(message);
  return pose;
}

}  // namespace

bool TagPoseOptions::isValid(std::string* error) const {
  if (!(max_reprojection_error_px > 0.0)) return common::reportInvalid(error, "tag_pose.max_reprojection_error_px must be > 0");
  if (!(max_distance > 0.0)) return common::reportInvalid(error, "tag_pose.max_distance must be > 0");
  if (!(min_ambiguity_ratio >= 1.0) || !std::isfinite(min_ambiguity_ratio)) {
    return common::reportInvalid(error, "tag_pose.min_ambiguity_ratio must be >= 1");
  }
  if (!(max_normal_deviation > 0.0 && max_normal_deviation <= M_PI)) {
    return common::reportInvalid(error, "tag_pose.max_normal_deviation must lie in (0, pi]");
  }
  return true;
}

const char* toString(TagPoseStatus status) {
  switch (status) {
    case TagPoseStatus::kOk: return "ok";
    case TagPoseStatus::kInvalidInput: return "invalid_input";
    case TagPoseStatus::kUndistortionFailed: return "undistortion_failed";
    case TagPoseStatus::kSolverFailed: return "solver_failed";
    case TagPoseStatus::kBehindCamera: return "behind_camera";
    case TagPoseStatus::kTooFar: return "too_far";
    case TagPoseStatus::kReprojectionError: return "reprojection_error";
    case TagPoseStatus::kAmbiguous: return "ambiguous";
    case TagPoseStatus::kNormalMismatch: return "normal_mismatch";
  }
  return "unknown";
}

std::array<Eigen::Vector3d, 4> tagCorners(double tag_size) {
  const double h = 0.5 * tag_size;
  // The order IPPE-square expects, which is also apriltag's corner order.
  return {Eigen::Vector3d(-h, h, 0.0), Eigen::Vector3d(h, h, 0.0), Eigen::Vector3d(h, -h, 0.0),
          Eigen::Vector3d(-h, -h, 0.0)};
}

TagPose estimateTagPose(const std::array<Eigen::Vector2d, 4>& corners_px, const common::PinholeCamera& camera,
                        double tag_size, const TagPoseOptions& options,
                        const std::optional<Eigen::Vector3d>& expected_normal_cam) {
  std::string error;
  if (!options.isValid(&error) || !camera.isValid(&error)) return fail(TagPoseStatus::kInvalidInput, error);
  if (!(tag_size > 0.0) || !std::isfinite(tag_size)) return fail(TagPoseStatus::kInvalidInput, "tag size must be > 0");
  for (const Eigen::Vector2d& corner : corners_px) {
    if (!corner.allFinite()) return fail(TagPoseStatus::kInvalidInput, "corners must be finite");
  }
  if (expected_normal_cam && !(expected_normal_cam->allFinite() && expected_normal_cam->norm() > 0.0)) {
    return fail(TagPoseStatus::kInvalidInput, "the expected normal must be a finite non-zero vector");
  }

  // Undistort with our model and solve on normalised coordinates (identity intrinsics), so
  // that OpenCV's distortion model never enters.
  const std::array<Eigen::Vector3d, 4> corners_tag = tagCorners(tag_size);
  std::vector<cv::Point3d> object;
  std::vector<cv::Point2d> normalised;
  for (std::size_t k = 0; k < 4; ++k) {
    const std::optional<Eigen::Vector2d> xy = camera.undistortPixel(corners_px[k]);
    if (!xy) return fail(TagPoseStatus::kUndistortionFailed, fmt::format("corner {} could not be undistorted", k));
    object.emplace_back(corners_tag[k].x(), corners_tag[k].y(), corners_tag[k].z());
    normalised.emplace_back(xy->x(), xy->y());
  }
  std::vector<cv::Mat> rvecs;
  std::vector<cv::Mat> tvecs;
  const cv::Mat identity = cv::Mat::eye(3, 3, CV_64F);
  int solutions = 0;
  try {
    solutions = cv::solvePnPGeneric(object, normalised, identity, cv::noArray(), rvecs, tvecs, false,
                                    cv::SOLVEPNP_IPPE_SQUARE);
  } catch (const cv::Exception& e) {
    return fail(TagPoseStatus::kSolverFailed, fmt::format("IPPE: {}", e.what()));
  }
  if (solutions < 1) return fail(TagPoseStatus::kSolverFailed, "IPPE returned no solution");

  std::vector<Candidate> candidates;
  for (int s = 0; s < solutions; ++s) {
    Candidate candidate;
    candidate.T_cam_tag = fromRodrigues(rvecs[static_cast<std::size_t>(s)], tvecs[static_cast<std::size_t>(s)]);
    if (!candidate.T_cam_tag.matrix().allFinite()) continue;
    candidate.rms_px = reprojectionRms(candidate.T_cam_tag, corners_tag, corners_px, camera);
    candidates.push_back(candidate);
  }
  if (candidates.empty()) return fail(TagPoseStatus::kSolverFailed, "IPPE returned no finite solution");
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) { return a.rms_px < b.rms_px; });

  TagPose pose;
  std::size_t chosen = 0;
  pose.alternative_error_px = candidates.size() > 1 ? candidates[1].rms_px : INFINITY;
  if (expected_normal_cam) {
    // The prior decides between the two solutions; reprojection still has to be good.
    const Eigen::Vector3d normal = expected_normal_cam->normalized();
    auto deviation = [&normal](const Candidate& c) {
      return std::acos(std::clamp(c.T_cam_tag.linear().col(2).dot(normal), -1.0, 1.0));
    };
    if (candidates.size() > 1 && deviation(candidates[1]) < deviation(candidates[0])) chosen = 1;
    if (candidates.size() > 1) pose.alternative_error_px = candidates[1 - chosen].rms_px;
    if (deviation(candidates[chosen]) > options.max_normal_deviation) {
      return fail(TagPoseStatus::kNormalMismatch,
                  fmt::format("the tag normal deviates {:.2f} rad from the prior", deviation(candidates[chosen])));
    }
  }
  pose.T_cam_tag = candidates[chosen].T_cam_tag;
  pose.reprojection_error_px = candidates[chosen].rms_px;
  const Eigen::Vector3d t = pose.T_cam_tag.translation();
  if (!(t.z() > 0.0) || !std::isfinite(pose.reprojection_error_px)) {
    return fail(TagPoseStatus::kBehindCamera, "the tag lies behind the camera");
  }
  if (t.norm() > options.max_distance) {
    return fail(TagPoseStatus::kTooFar, fmt::format("the tag is {:.1f} m away (limit {:.1f} m)", t.norm(), options.max_distance));
  }
  if (pose.reprojection_error_px > options.max_reprojection_error_px) {
    return fail(TagPoseStatus::kReprojectionError,
                fmt::format("reprojection error {:.2f} px (limit {:.2f} px)", pose.reprojection_error_px,
                            options.max_reprojection_error_px));
  }
  if (!expected_normal_cam && pose.alternative_error_px < options.min_ambiguity_ratio * pose.reprojection_error_px) {
    return fail(TagPoseStatus::kAmbiguous,
                fmt::format("both solutions fit ({:.3f} px and {:.3f} px)", pose.reprojection_error_px,
                            pose.alternative_error_px));
  }
  pose.status = TagPoseStatus::kOk;
  return pose;
}

}  // namespace quadtrack::target
