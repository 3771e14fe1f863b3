#include "vio/pose_manifold.hpp"

#include "common/rotation.hpp"

namespace quadtrack::vio {

bool PoseManifold::Plus(const double* x, const double* delta, double* x_plus_delta) const {
  Eigen::Map<Eigen::Vector3d> p_out(x_plus_delta);
  Eigen::Map<Eigen::Quaterniond> q_out(x_plus_delta + 3);
  p_out = posePosition(x) + Eigen::Map<const Eigen::Vector3d>(delta);
  q_out = (poseRotation(x) * common::expQuaternion(Eigen::Map<const Eigen::Vector3d>(delta + 3))).normalized();
  return true;
}

Eigen::Matrix<double, kPoseSize, kPoseTangentSize, Eigen::RowMajor> posePlusJacobian(const double* x) {
  // d(q ⊗ [½δθ, 1])/dδθ at 0: vector part ½(w I + [v]×), scalar part −½ vᵀ.
  const Eigen::Quaterniond q = poseRotation(x);
  Eigen::Matrix<double, kPoseSize, kPoseTangentSize, Eigen::RowMajor> P;
  P.setZero();
  P.topLeftCorner<3, 3>().setIdentity();
  P.block<3, 3>(3, 3) = 0.5 * (q.w() * Eigen::Matrix3d::Identity() + common::skew(q.vec()));
  P.block<1, 3>(6, 3) = -0.5 * q.vec().transpose();
  return P;
}

Eigen::Matrix<double, kPoseTangentSize, kPoseSize> posePlusJacobianPseudoInverse(const double* x) {
  Eigen::Matrix<double, kPoseTangentSize, kPoseSize> P_pinv = posePlusJacobian(x).transpose();
  P_pinv.bottomRows<3>() *= 4.0;
  return P_pinv;
}

bool PoseManifold::PlusJacobian(const double* x, double* jacobian) const {
  Eigen::Map<Eigen::Matrix<double, kPoseSize, kPoseTangentSize, Eigen::RowMajor>> P(jacobian);
  P = posePlusJacobian(x);
  return true;
}

bool PoseManifold::Minus(const double* y, const double* x, double* y_minus_x) const {
  Eigen::Map<Eigen::Vector3d> dp(y_minus_x);
  Eigen::Map<Eigen::Vector3d> dtheta(y_minus_x + 3);
  dp = posePosition(y) - posePosition(x);
  dtheta = common::logQuaternion(poseRotation(x).conjugate() * poseRotation(y));
  return true;
}

bool PoseManifold::MinusJacobian(const double* x, double* jacobian) const {
  Eigen::Map<Eigen::Matrix<double, kPoseTangentSize, kPoseSize, Eigen::RowMajor>> M(jacobian);
  M = posePlusJacobianPseudoInverse(x);
  return true;
}

}  // namespace quadtrack::vio
