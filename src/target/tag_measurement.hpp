#pragma once
// The EKF measurement of eq. (3), z = [px, py, θ] (UGV position and heading, world ENU),
// from a tag pose in the camera: T_world_ugv = T_world_body · T_body_cam · T_cam_tag · T_ugv_tag⁻¹.

#include <string>

#include <Eigen/Geometry>

namespace quadtrack::target {

/// The tag lying flat on the UGV's top, centre at `height` m above the UGV origin (on the
/// ground), printed top edge towards the UGV's front: tag x = -y_ugv, y = -x_ugv, z = -z_ugv.
Eigen::Isometry3d flatTagMount(double height);

/// How the tag is mounted and what a plausible UGV pose is.
struct TagMeasurementOptions {
  Eigen::Isometry3d T_ugv_tag = flatTagMount(0.2);
  double max_tilt = 0.35;  ///< rad between the UGV's z axis and world up (it drives on flat ground)

  /// False, with a message naming the option, for a non-rigid mount or a bad limit.
  bool isValid(std::string* error) const;
};

/// The measurement and the UGV pose it came from.
struct TagMeasurement {
  bool ok = false;
  std::string message;                                   ///< why not ok
  Eigen::Vector3d z = Eigen::Vector3d::Zero();           ///< [px m, py m, θ rad in (-π, π]]
  Eigen::Isometry3d T_world_ugv = Eigen::Isometry3d::Identity();
  double tilt = 0.0;                                     ///< rad
};

/// Converts T_cam_tag into z with the UAV pose and the camera mounting.
TagMeasurement measurementFromTag(const Eigen::Isometry3d& T_world_body, const Eigen::Isometry3d& T_body_cam,
                                  const Eigen::Isometry3d& T_cam_tag, const TagMeasurementOptions& options);

/// The tag's z axis expected in the camera frame for an upright UGV with heading
/// `ugv_heading` (rad): the prior that resolves IPPE's two solutions (see estimateTagPose).
Eigen::Vector3d expectedTagNormalCam(const Eigen::Isometry3d& T_world_body, const Eigen::Isometry3d& T_body_cam,
                                     const Eigen::Isometry3d& T_ugv_tag, double ugv_heading = 0.0);

}  // namespace quadtrack::target
