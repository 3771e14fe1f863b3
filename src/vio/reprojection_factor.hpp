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

/// The image-plane velocities (normalised units per s) of an observation's two points, for
/// the time-offset variants: a correction δt of the image stamps moves each point by δt·v
/// (VINS-Mono's online temporal calibration, Qin and Shen, IROS 2018).
struct ObservationVelocity {
  Eigen::Vector2d host_norm_s = Eigen::Vector2d::Zero();      ///< of the host bearing (left camera)
  Eigen::Vector2d observed_norm_s = Eigen::Vector2d::Zero();  ///< of the observation
};

namespace detail {

/// The geometry of eq. (7) between two keyframes, precomputed once per observation.
struct TwoViewReprojection {
  explicit TwoViewReprojection(const ReprojectionGeometry& geometry);
  /// r for the host bearing (x, y, 1) and the observation xy_observed, and the Jacobians that
  /// are not null (ambient pose blocks; λ; ∂r/∂(x, y) of the bearing, 2 × 2 column-major).
  bool evaluate(const Eigen::Vector2d& xy_host, const Eigen::Vector2d& xy_observed, const double* pose_h,
                const double* pose_i, double inverse_depth, double* residuals, double* jacobian_h, double* jacobian_i,
                double* jacobian_inverse_depth, Eigen::Matrix2d* dr_dxy_host) const;

  double scale;
  Eigen::Matrix3d R_body_host_cam;
  Eigen::Vector3d p_body_host_cam;
  Eigen::Matrix3d R_target_cam_body;
  Eigen::Vector3d p_body_target_cam;
};

/// The geometry of eq. (7) within the host keyframe (left to right camera).
struct StereoReprojection {
  explicit StereoReprojection(const ReprojectionGeometry& geometry);
  /// As TwoViewReprojection::evaluate, with λ the only parameter.
  bool evaluate(const Eigen::Vector2d& xy_host, const Eigen::Vector2d& xy_observed, double inverse_depth,
                double* residuals, double* jacobian_inverse_depth, Eigen::Matrix2d* dr_dxy_host) const;

  double scale;
  Eigen::Matrix3d R_target_cam_host_cam;
  Eigen::Vector3d p_target_cam_host_cam;
};

}  // namespace detail

/// eq. (7) between two keyframes: parameter blocks pose_h (7), pose_i (7), λ (1).
class ReprojectionFactor final : public ceres::SizedCostFunction<2, kPoseSize, kPoseSize, 1> {
 public:
  explicit ReprojectionFactor(const ReprojectionGeometry& geometry);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  ReprojectionGeometry g_;
  detail::TwoViewReprojection reprojection_;
};

/// ReprojectionFactor with the camera-IMU time-offset correction δt (s) as a fourth block:
/// both points moved to the state's time, xy + δt·v.
class TimeOffsetReprojectionFactor final : public ceres::SizedCostFunction<2, kPoseSize, kPoseSize, 1, 1> {
 public:
  TimeOffsetReprojectionFactor(const ReprojectionGeometry& geometry, const ObservationVelocity& velocity);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  ReprojectionGeometry g_;
  ObservationVelocity velocity_;
  detail::TwoViewReprojection reprojection_;
};

/// eq. (7) within the host keyframe (its right camera): only λ (1) is a parameter.
class StereoReprojectionFactor final : public ceres::SizedCostFunction<2, 1> {
 public:
  explicit StereoReprojectionFactor(const ReprojectionGeometry& geometry);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  ReprojectionGeometry g_;
  detail::StereoReprojection reprojection_;
};

/// StereoReprojectionFactor with the time-offset correction δt (s) as a second block.
class TimeOffsetStereoReprojectionFactor final : public ceres::SizedCostFunction<2, 1, 1> {
 public:
  TimeOffsetStereoReprojectionFactor(const ReprojectionGeometry& geometry, const ObservationVelocity& velocity);
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

 private:
  ReprojectionGeometry g_;
  ObservationVelocity velocity_;
  detail::StereoReprojection reprojection_;
};

}  // namespace quadtrack::vio
