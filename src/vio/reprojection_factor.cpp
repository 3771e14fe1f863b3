#include "vio/reprojection_factor.hpp"

#include <cmath>

#include "common/rotation.hpp"

namespace quadtrack::vio {

namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using Matrix23d = Eigen::Matrix<double, 2, 3>;

// Writes r = scale·(z − π(p_cam)) and returns ∂r/∂p_cam; false for a point at the camera plane.
bool projectResidual(const Vector3d& p_cam, const ReprojectionGeometry& g, double* residuals, Matrix23d* dr_dp) {
  if (!(std::abs(p_cam.z()) > 1e-9) || !p_cam.allFinite()) return false;
  const double inverse_z = 1.0 / p_cam.z();
  residuals[0] = g.scale * (g.xy_observed_norm.x() - p_cam.x() * inverse_z);
  residuals[1] = g.scale * (g.xy_observed_norm.y() - p_cam.y() * inverse_z);
  *dr_dp << inverse_z, 0.0, -p_cam.x() * inverse_z * inverse_z, 0.0, inverse_z, -p_cam.y() * inverse_z * inverse_z;
  *dr_dp *= -g.scale;
  return true;
}

}  // namespace

ReprojectionFactor::ReprojectionFactor(const ReprojectionGeometry& geometry)
    : g_(geometry),
      bearing_host_(geometry.xy_host_norm.x(), geometry.xy_host_norm.y(), 1.0),
      R_body_host_cam_(geometry.T_body_host_cam.linear()),
      p_body_host_cam_(geometry.T_body_host_cam.translation()),
      R_target_cam_body_(geometry.T_body_target_cam.linear().transpose()),
      p_body_target_cam_(geometry.T_body_target_cam.translation()) {}

// With right perturbations R ← R Exp(δθ): ∂p_world/∂δθ_h = −R_h [p_host_body]×,
// ∂p_target_body/∂δp_i = −R_iᵀ, ∂p_target_body/∂δθ_i = [p_target_body]×,
// ∂p_host_cam/∂λ = −bearing / λ².
bool ReprojectionFactor::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const double inverse_depth = parameters[2][0];
  const Matrix3d R_world_h = poseRotation(parameters[0]).toRotationMatrix();
  const Matrix3d R_world_i = poseRotation(parameters[1]).toRotationMatrix();
  const Vector3d p_host_cam = bearing_host_ / inverse_depth;
  const Vector3d p_host_body = R_body_host_cam_ * p_host_cam + p_body_host_cam_;
  const Vector3d p_world = R_world_h * p_host_body + posePosition(parameters[0]);
  const Vector3d p_target_body = R_world_i.transpose() * (p_world - posePosition(parameters[1]));
  const Vector3d p_target_cam = R_target_cam_body_ * (p_target_body - p_body_target_cam_);
  Matrix23d dr_dcam;
  if (!projectResidual(p_target_cam, g_, residuals, &dr_dcam)) return false;
  if (jacobians == nullptr) return true;
  const Matrix23d dr_dbody = dr_dcam * R_target_cam_body_;
  const Matrix23d dr_dworld = dr_dbody * R_world_i.transpose();
  if (jacobians[0] != nullptr) {
    Eigen::Matrix<double, 2, 6> tangent;
    tangent << dr_dworld, -dr_dworld * R_world_h * common::skew(p_host_body);
    Eigen::Map<Eigen::Matrix<double, 2, kPoseSize, Eigen::RowMajor>> ambient(jacobians[0]);
    ambient = tangent * posePlusJacobianPseudoInverse(parameters[0]);
  }
  if (jacobians[1] != nullptr) {
    Eigen::Matrix<double, 2, 6> tangent;
    tangent << -dr_dworld, dr_dbody * common::skew(p_target_body);
    Eigen::Map<Eigen::Matrix<double, 2, kPoseSize, Eigen::RowMajor>> ambient(jacobians[1]);
    ambient = tangent * posePlusJacobianPseudoInverse(parameters[1]);
  }
  if (jacobians[2] != nullptr) {
    Eigen::Map<Eigen::Vector2d> d_inverse_depth(jacobians[2]);
    d_inverse_depth = dr_dworld * R_world_h * R_body_host_cam_ * (-bearing_host_ / (inverse_depth * inverse_depth));
  }
  return true;
}

StereoReprojectionFactor::StereoReprojectionFactor(const ReprojectionGeometry& geometry)
    : g_(geometry), bearing_host_(geometry.xy_host_norm.x(), geometry.xy_host_norm.y(), 1.0) {
  const Eigen::Isometry3d T_target_host = geometry.T_body_target_cam.inverse() * geometry.T_body_host_cam;
  R_target_cam_host_cam_ = T_target_host.linear();
  p_target_cam_host_cam_ = T_target_host.translation();
}

bool StereoReprojectionFactor::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const double inverse_depth = parameters[0][0];
  const Vector3d p_target_cam = R_target_cam_host_cam_ * (bearing_host_ / inverse_depth) + p_target_cam_host_cam_;
  Matrix23d dr_dcam;
  if (!projectResidual(p_target_cam, g_, residuals, &dr_dcam)) return false;
  if (jacobians != nullptr && jacobians[0] != nullptr) {
    Eigen::Map<Eigen::Vector2d> d_inverse_depth(jacobians[0]);
    d_inverse_depth = dr_dcam * R_target_cam_host_cam_ * (-bearing_host_ / (inverse_depth * inverse_depth));
  }
  return true;
}

}  // namespace quadtrack::vio
