#pragma once
// The visual residual of eq. (7): a landmark stored as inverse depth λ along its bearing in
// the left camera of its host keyframe h, reprojected into camera c of keyframe i,
//   r = z − π(T_BCᶜ⁻¹ T_i⁻¹ T_h T_BCˡ · (1/λ) π⁻¹(u, v)),
// on the undistorted normalised image plane, scaled by focal_px / σ_px so that a unit of
// residual is one standard deviation of the corner in pixels (and the Huber threshold of
// eq. (5) reads in those units). Analytic Jacobians (tested against automatic
// differentiation), on the tangent of pose_manifold.hpp.

#include <ceres/sized_cost_function.h>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "vio/pose_manifold.hpp"

namespace quadtrack::vio {

/// The fixed geometry of one observation: host bearing, observed point, extrinsics, scale.
struct ReprojectionGeometry {
  Eigen::Vector2d xy_host_norm = Eigen::Vector2d::Zero();      ///< undistorted bearing, host's left camera
  Eigen::Vector2d xy_observed_norm = Eigen::Vector2d::Zero();  ///< undistorted observation, target camera
  Eigen::Isometry3d T_body_host_cam = Eigen::Isometry3d::Identity();    ///< host (left) camera in the body
  Eigen::Isometry3d T_body_target_cam = Eigen::Isometry3d::Identity();  ///< observing camera in the body
  double scale = 1.0;                                          ///< focal_px / σ_px
};

/// eq. (7) between two keyframes: parameter blocks pose_h (7), pose_i (7), λ (1).
class ReprojectionFactor final : public ceres::SizedCostFunction<2, kPoseSize, kPoseSize, 1> {
 public:
  explicit ReprojectionFactor(const ReprojectionGeometry& geometry);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  ReprojectionGeometry g_;
  Eigen::Vector3d bearing_host_;
  Eigen::Matrix3d R_body_host_cam_;
  Eigen::Vector3d p_body_host_cam_;
  Eigen::Matrix3d R_target_cam_body_;
  Eigen::Vector3d p_body_target_cam_;
};

/// eq. (7) within the host keyframe (its right camera): only λ (1) is a parameter.
class StereoReprojectionFactor final : public ceres::SizedCostFunction<2, 1> {
 public:
  explicit StereoReprojectionFactor(const ReprojectionGeometry& geometry);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  ReprojectionGeometry g_;
  Eigen::Vector3d bearing_host_;
  Eigen::Matrix3d R_target_cam_host_cam_;
  Eigen::Vector3d p_target_cam_host_cam_;
};

}  // namespace quadtrack::vio
