#include "vio/reprojection_factor.hpp"

#include <cmath>

#include "common/rotation.hpp"

namespace quadtrack::vio {

namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using Matrix23d = Eigen::Matrix<double, 2, 3>;

// Writes r = scale·(z − π(p_cam)) and returns ∂r/∂p_cam; false for a point at the camera plane.
bool projectResidual(const Vector3d& p_cam, const Eigen::Vector2d& xy_observed, double scale, double* residuals,
                     Matrix23d* dr_dp) {
  if (!(std::abs(p_cam.z()) > 1e-9) || !p_cam.allFinite()) return false;
  const double inverse_z = 1.0 / p_cam.z();
  residuals[0] = scale * (xy_observed.x() - p_cam.x() * inverse_z);
  residuals[1] = scale * (xy_observed.y() - p_cam.y() * inverse_z);
  *dr_dp << inverse_z, 0.0, -p_cam.x() * inverse_z * inverse_z, 0.0, inverse_z, -p_cam.y() * inverse_z * inverse_z;
  *dr_dp *= -scale;
  return true;
}

/// The Jacobian block k when Ceres asks for it, else null.
double* jacobianOf(double** jacobians, int k) { return jacobians != nullptr ? jacobians[k] : nullptr; }

/// The observation's points moved by the time-offset correction δt along their velocities.
struct MovedPoints {
  Eigen::Vector2d xy_host;
  Eigen::Vector2d xy_observed;
};
MovedPoints movedBy(const ReprojectionGeometry& g, const ObservationVelocity& v, double dt_s) {
  return {g.xy_host_norm + dt_s * v.host_norm_s, g.xy_observed_norm + dt_s * v.observed_norm_s};
}

/// r at the points moved by δt, and ∂r/∂δt into jacobian_time unless null: through the host
/// bearing, and through the observation (r = scale·(z − π), so +scale·v). `evaluate(xy_host,
/// xy_observed, dr_dxy_host)` is the plain factor's core with its other Jacobians bound.
template <typename Evaluate>
bool evaluateMoved(const ReprojectionGeometry& g, const ObservationVelocity& v, double dt_s, double* jacobian_time,
                   const Evaluate& evaluate) {
  const MovedPoints moved = movedBy(g, v, dt_s);
  Eigen::Matrix2d dr_dxy_host;
  if (!evaluate(moved.xy_host, moved.xy_observed, jacobian_time != nullptr ? &dr_dxy_host : nullptr)) return false;
  if (jacobian_time != nullptr) {
    Eigen::Map<Eigen::Vector2d>{jacobian_time} = dr_dxy_host * v.host_norm_s + g.scale * v.observed_norm_s;
  }
  return true;
}

}  // namespace

namespace detail {

TwoViewReprojection::TwoViewReprojection(const ReprojectionGeometry& geometry)
    : scale(geometry.scale),
      R_body_host_cam(geometry.T_body_host_cam.linear()),
      p_body_host_cam(geometry.T_body_host_cam.translation()),
      R_target_cam_body(geometry.T_body_target_cam.linear().transpose()),
      p_body_target_cam(geometry.T_body_target_cam.translation()) {}

// With right perturbations R ← R Exp(δθ): ∂p_world/∂δθ_h = −R_h [p_host_body]×,
// ∂p_target_body/∂δp_i = −R_iᵀ, ∂p_target_body/∂δθ_i = [p_target_body]×,
// ∂p_host_cam/∂λ = −bearing / λ², ∂p_host_cam/∂(x, y) = [I₂; 0] / λ.
bool TwoViewReprojection::evaluate(const Eigen::Vector2d& xy_host, const Eigen::Vector2d& xy_observed,
                                   const double* pose_h, const double* pose_i, double inverse_depth, double* residuals,
                                   double* jacobian_h, double* jacobian_i, double* jacobian_inverse_depth,
                                   Eigen::Matrix2d* dr_dxy_host) const {
  const Vector3d bearing_host(xy_host.x(), xy_host.y(), 1.0);
  const Matrix3d R_world_h = poseRotation(pose_h).toRotationMatrix();
  const Matrix3d R_world_i = poseRotation(pose_i).toRotationMatrix();
  const Vector3d p_host_cam = bearing_host / inverse_depth;
  const Vector3d p_host_body = R_body_host_cam * p_host_cam + p_body_host_cam;
  const Vector3d p_world = R_world_h * p_host_body + posePosition(pose_h);
  const Vector3d p_target_body = R_world_i.transpose() * (p_world - posePosition(pose_i));
  const Vector3d p_target_cam = R_target_cam_body * (p_target_body - p_body_target_cam);
  Matrix23d dr_dcam;
  if (!projectResidual(p_target_cam, xy_observed, scale, residuals, &dr_dcam)) return false;
  const Matrix23d dr_dbody = dr_dcam * R_target_cam_body;
  const Matrix23d dr_dworld = dr_dbody * R_world_i.transpose();
  if (jacobian_h != nullptr) {
    Eigen::Matrix<double, 2, 6> tangent;
    tangent << dr_dworld, -dr_dworld * R_world_h * common::skew(p_host_body);
    Eigen::Map<Eigen::Matrix<double, 2, kPoseSize, Eigen::RowMajor>> ambient(jacobian_h);
    ambient = tangent * posePlusJacobianPseudoInverse(pose_h);
  }
  if (jacobian_i != nullptr) {
    Eigen::Matrix<double, 2, 6> tangent;
    tangent << -dr_dworld, dr_dbody * common::skew(p_target_body);
    Eigen::Map<Eigen::Matrix<double, 2, kPoseSize, Eigen::RowMajor>> ambient(jacobian_i);
    ambient = tangent * posePlusJacobianPseudoInverse(pose_i);
  }
  const Matrix23d dr_dhost_cam = dr_dworld * R_world_h * R_body_host_cam;
  if (jacobian_inverse_depth != nullptr) {
    Eigen::Map<Eigen::Vector2d>{jacobian_inverse_depth} =
        dr_dhost_cam * (-bearing_host / (inverse_depth * inverse_depth));
  }
  if (dr_dxy_host != nullptr) *dr_dxy_host = dr_dhost_cam.leftCols<2>() / inverse_depth;
  return true;
}

StereoReprojection::StereoReprojection(const ReprojectionGeometry& geometry) : scale(geometry.scale) {
  const Eigen::Isometry3d T_target_host = geometry.T_body_target_cam.inverse() * geometry.T_body_host_cam;
  R_target_cam_host_cam = T_target_host.linear();
  p_target_cam_host_cam = T_target_host.translation();
}

bool StereoReprojection::evaluate(const Eigen::Vector2d& xy_host, const Eigen::Vector2d& xy_observed,
                                  double inverse_depth, double* residuals, double* jacobian_inverse_depth,
                                  Eigen::Matrix2d* dr_dxy_host) const {
  const Vector3d bearing_host(xy_host.x(), xy_host.y(), 1.0);
  const Vector3d p_target_cam = R_target_cam_host_cam * (bearing_host / inverse_depth) + p_target_cam_host_cam;
  Matrix23d dr_dcam;
  if (!projectResidual(p_target_cam, xy_observed, scale, residuals, &dr_dcam)) return false;
  const Matrix23d dr_dhost_cam = dr_dcam * R_target_cam_host_cam;
  if (jacobian_inverse_depth != nullptr) {
    Eigen::Map<Eigen::Vector2d>{jacobian_inverse_depth} =
        dr_dhost_cam * (-bearing_host / (inverse_depth * inverse_depth));
  }
  if (dr_dxy_host != nullptr) *dr_dxy_host = dr_dhost_cam.leftCols<2>() / inverse_depth;
  return true;
}

}  // namespace detail

ReprojectionFactor::ReprojectionFactor(const ReprojectionGeometry& geometry) : g_(geometry), reprojection_(geometry) {}

bool ReprojectionFactor::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  return reprojection_.evaluate(g_.xy_host_norm, g_.xy_observed_norm, parameters[0], parameters[1], parameters[2][0],
                                residuals, jacobianOf(jacobians, 0), jacobianOf(jacobians, 1),
                                jacobianOf(jacobians, 2), nullptr);
}

TimeOffsetReprojectionFactor::TimeOffsetReprojectionFactor(const ReprojectionGeometry& geometry,
                                                           const ObservationVelocity& velocity)
    : g_(geometry), velocity_(velocity), reprojection_(geometry) {}

bool TimeOffsetReprojectionFactor::Evaluate(double const* const* parameters, double* residuals,
                                            double** jacobians) const {
  return evaluateMoved(g_, velocity_, parameters[3][0], jacobianOf(jacobians, 3),
                       [&](const Eigen::Vector2d& host, const Eigen::Vector2d& observed, Eigen::Matrix2d* dr_dxy) {
                         return reprojection_.evaluate(host, observed, parameters[0], parameters[1],
                                                       parameters[2][0], residuals, jacobianOf(jacobians, 0),
                                                       jacobianOf(jacobians, 1), jacobianOf(jacobians, 2), dr_dxy);
                       });
}

StereoReprojectionFactor::StereoReprojectionFactor(const ReprojectionGeometry& geometry)
    : g_(geometry), reprojection_(geometry) {}

bool StereoReprojectionFactor::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  return reprojection_.evaluate(g_.xy_host_norm, g_.xy_observed_norm, parameters[0][0], residuals,
                                jacobianOf(jacobians, 0), nullptr);
}

TimeOffsetStereoReprojectionFactor::TimeOffsetStereoReprojectionFactor(const ReprojectionGeometry& geometry,
                                                                       const ObservationVelocity& velocity)
    : g_(geometry), velocity_(velocity), reprojection_(geometry) {}

bool TimeOffsetStereoReprojectionFactor::Evaluate(double const* const* parameters, double* residuals,
                                                  double** jacobians) const {
  return evaluateMoved(g_, velocity_, parameters[1][0], jacobianOf(jacobians, 1),
                       [&](const Eigen::Vector2d& host, const Eigen::Vector2d& observed, Eigen::Matrix2d* dr_dxy) {
                         return reprojection_.evaluate(host, observed, parameters[0][0], residuals,
                                                       jacobianOf(jacobians, 0), dr_dxy);
                       });
}

}  // namespace quadtrack::vio
