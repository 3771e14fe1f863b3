#include "vio/imu_factor.hpp"

#include "common/rotation.hpp"

namespace quadtrack::vio {

namespace {

using common::skew;
using Eigen::Matrix3d;
using Eigen::Vector3d;

}  // namespace

NavState navStateFromBlocks(const double* pose, const double* speed_bias) {
  NavState state;
  state.p_world_body = posePosition(pose);
  state.q_world_body = poseRotation(pose);
  state.v_world = Eigen::Map<const Vector3d>(speed_bias);
  state.bias.gyroscope = Eigen::Map<const Vector3d>(speed_bias + 3);
  state.bias.accelerometer = Eigen::Map<const Vector3d>(speed_bias + 6);
  return state;
}

void navStateToBlocks(const NavState& state, double* pose, double* speed_bias) {
  Eigen::Map<Vector3d> p_world_body(pose);
  Eigen::Map<Eigen::Quaterniond> q_world_body(pose + 3);
  Eigen::Map<Eigen::Matrix<double, kSpeedBiasSize, 1>> block(speed_bias);
  p_world_body = state.p_world_body;
  q_world_body = state.q_world_body.normalized();
  block << state.v_world, state.bias.gyroscope, state.bias.accelerometer;
}

ImuFactor::ImuFactor(const ImuPreintegration* preintegration, const Eigen::Vector3d& g_world)
    : preintegration_(preintegration), g_world_(g_world) {
  const Matrix15d information = preintegration_->covariance().ldlt().solve(Matrix15d::Identity());
  sqrt_information_ = Eigen::LLT<Matrix15d>(0.5 * (information + information.transpose())).matrixU();
}

// Derivatives of eq. (6) for right perturbations R ← R Exp(δθ), with E = ΔR̂ᵀ R_iᵀ R_j and
// r_R = Log(E) (Forster et al., appendix): ∂r_R/∂δθ_j = J_r⁻¹(r_R),
// ∂r_R/∂δθ_i = −J_r⁻¹(r_R) R_jᵀ R_i, ∂r_R/∂b_g = −J_r⁻¹(r_R) Eᵀ J_r(J_Rg δb_g) J_Rg.
Vector15d ImuFactor::residualAndJacobians(double const* const* parameters, TangentJacobians* jacobians) const {
  const NavState state_i = navStateFromBlocks(parameters[0], parameters[1]);
  const NavState state_j = navStateFromBlocks(parameters[2], parameters[3]);
  const Vector15d r = preintegration_->residual(state_i, state_j, g_world_);
  if (jacobians == nullptr) return r;

  const ImuPreintegration& pre = *preintegration_;
  const double dt = pre.deltaTime();
  const Matrix3d R_i = state_i.q_world_body.toRotationMatrix();
  const Matrix3d R_j = state_j.q_world_body.toRotationMatrix();
  const Eigen::Matrix<double, 9, 6>& B = pre.biasJacobian();
  const Matrix3d J_Rg = B.block<3, 3>(kRotation, 0);
  const Vector3d phi_bias = J_Rg * (state_i.bias.gyroscope - pre.linearisationBias().gyroscope);
  const Matrix3d E = common::expSO3(r.segment<3>(kRotation));
  const Matrix3d Jr_inv = common::rightJacobianInverseSO3(r.segment<3>(kRotation));

  TangentJacobians& J = *jacobians;
  J.pose_i.setZero();
  J.pose_j.setZero();
  J.speed_bias_i.setZero();
  J.speed_bias_j.setZero();
  const Vector3d dp_world = state_j.p_world_body - state_i.p_world_body - state_i.v_world * dt - 0.5 * g_world_ * dt * dt;
  const Vector3d dv_world = state_j.v_world - state_i.v_world - g_world_ * dt;

  J.pose_i.block<3, 3>(kPosition, 0) = -R_i.transpose();
  J.pose_i.block<3, 3>(kPosition, 3) = skew(R_i.transpose() * dp_world);
  J.pose_i.block<3, 3>(kRotation, 3) = -Jr_inv * R_j.transpose() * R_i;
  J.pose_i.block<3, 3>(kVelocity, 3) = skew(R_i.transpose() * dv_world);

  J.speed_bias_i.block<3, 3>(kPosition, 0) = -R_i.transpose() * dt;
  J.speed_bias_i.block<3, 6>(kPosition, 3) = -B.block<3, 6>(kPosition, 0);
  J.speed_bias_i.block<3, 3>(kRotation, 3) = -Jr_inv * E.transpose() * common::rightJacobianSO3(phi_bias) * J_Rg;
  J.speed_bias_i.block<3, 3>(kVelocity, 0) = -R_i.transpose();
  J.speed_bias_i.block<3, 6>(kVelocity, 3) = -B.block<3, 6>(kVelocity, 0);
  J.speed_bias_i.block<6, 6>(kGyroBias, 3) = -Eigen::Matrix<double, 6, 6>::Identity();

  J.pose_j.block<3, 3>(kPosition, 0) = R_i.transpose();
  J.pose_j.block<3, 3>(kRotation, 3) = Jr_inv;
  J.speed_bias_j.block<3, 3>(kVelocity, 0) = R_i.transpose();
  J.speed_bias_j.block<6, 6>(kGyroBias, 3) = Eigen::Matrix<double, 6, 6>::Identity();
  return r;
}

bool ImuFactor::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const Matrix15d& S = sqrt_information_;
  TangentJacobians tangent;
  const bool want_jacobians = jacobians != nullptr;
  const Vector15d r = residualAndJacobians(parameters, want_jacobians ? &tangent : nullptr);
  Eigen::Map<Vector15d> whitened(residuals);
  whitened = S * r;
  if (!want_jacobians) return true;
  const auto writePose = [&](double* out, const Eigen::Matrix<double, 15, 6>& tangent_jacobian, const double* pose) {
    Eigen::Map<Eigen::Matrix<double, 15, kPoseSize, Eigen::RowMajor>> ambient(out);
    ambient = S * tangent_jacobian * posePlusJacobianPseudoInverse(pose);
  };
  const auto writeSpeedBias = [&](double* out, const Eigen::Matrix<double, 15, 9>& tangent_jacobian) {
    Eigen::Map<Eigen::Matrix<double, 15, kSpeedBiasSize, Eigen::RowMajor>> ambient(out);
    ambient = S * tangent_jacobian;
  };
  if (jacobians[0] != nullptr) writePose(jacobians[0], tangent.pose_i, parameters[0]);
  if (jacobians[1] != nullptr) writeSpeedBias(jacobians[1], tangent.speed_bias_i);
  if (jacobians[2] != nullptr) writePose(jacobians[2], tangent.pose_j, parameters[2]);
  if (jacobians[3] != nullptr) writeSpeedBias(jacobians[3], tangent.speed_bias_j);
  return true;
}

}  // namespace quadtrack::vio
