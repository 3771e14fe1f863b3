#pragma once
// Pose of an AprilTag in the camera frame from its four corners: corners undistorted with
// the camera model, then OpenCV's IPPE-square solver, which returns both poses a planar
// square admits. Keeping both is what lets us reject (or, with a prior on the tag's
// normal, resolve) the flip ambiguity of small or fronto-parallel tags.

#include <array>
#include <optional>
#include <string>

#include <Eigen/Geometry>

#include "common/pinhole_camera.hpp"

namespace quadtrack::target {

/// Plausibility limits of a tag pose.
struct TagPoseOptions {
  double max_reprojection_error_px = 1.5;  ///< RMS over the four corners
  double max_distance = 15.0;              ///< m, camera to tag centre
  /// Without a normal prior, the second solution's RMS error must exceed the best one's
  /// by this factor, else the pose is ambiguous.
  double min_ambiguity_ratio = 3.0;
  /// With a normal prior, the chosen solution's tag z axis may deviate from it by this much, rad.
  double max_normal_deviation = 0.5;

  /// False, with a message naming the option, when a value is out of range.
  bool isValid(std::string* error) const;
};

/// Outcome of a pose estimate.
enum class TagPoseStatus {
  kOk,
  kInvalidInput,        ///< bad options, tag size, camera or corners
  kUndistortionFailed,  ///< a corner could not be undistorted
  kSolverFailed,        ///< IPPE returned no solution
  kBehindCamera,
  kTooFar,
  kReprojectionError,   ///< the best solution does not explain the corners
  kAmbiguous,           ///< two solutions explain the corners about equally well
  kNormalMismatch,      ///< no solution agrees with the normal prior
};

/// Stable lower-case name of a status.
const char* toString(TagPoseStatus status);

/// The estimate. Tag frame: origin at the centre, x right and y down as printed, z into
/// the tag (apriltag's convention); corners at (∓s/2, ±s/2, 0) in detection order.
struct TagPose {
  TagPoseStatus status = TagPoseStatus::kInvalidInput;
  std::string message;
  Eigen::Isometry3d T_cam_tag = Eigen::Isometry3d::Identity();
  double reprojection_error_px = 0.0;   ///< RMS of the chosen solution, distorted pixels
  double alternative_error_px = 0.0;    ///< RMS of the other IPPE solution (inf if none)
  bool ok() const { return status == TagPoseStatus::kOk; }
};

/// Tag corner positions in the tag frame for a tag of edge `tag_size` (m), detection order.
std::array<Eigen::Vector3d, 4> tagCorners(double tag_size);

/// Estimates T_cam_tag from detected corners (px). `expected_normal_cam`, when given, is the
/// tag's z axis expected in the camera frame (e.g. from the UAV attitude and a tag lying flat).
TagPose estimateTagPose(const std::array<Eigen::Vector2d, 4>& corners_px, const common::PinholeCamera& camera,
                        double tag_size, const TagPoseOptions& options,
                        const std::optional<Eigen::Vector3d>& expected_normal_cam = std::nullopt);

}  // namespace quadtrack::target
