#pragma once
// The parameter blocks of the sliding window's keyframe state (eq. 4) and the manifold of
// its pose block. A pose is stored as 7 doubles [p_x p_y p_z q_x q_y q_z q_w] (Eigen's
// coefficient order) and perturbed on the right, as the preintegration's error state:
//   p ⊕ δp = p + δp,   q ⊕ δθ = q ⊗ Exp(δθ).
// Cost functions that know their Jacobian with respect to the tangent (δp, δθ) give Ceres
// the ambient Jacobian J_tangent · P⁺, where P is PlusJacobian and P⁺ = diag(I, 4Pᵀ) its
// pseudo-inverse (PᵀP = ¼ I for a unit quaternion); then J_ambient · P = J_tangent exactly.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <ceres/manifold.h>

namespace quadtrack::vio {

inline constexpr int kPoseSize = 7;        ///< ambient size of a pose block
inline constexpr int kPoseTangentSize = 6;  ///< tangent size of a pose block
inline constexpr int kSpeedBiasSize = 9;    ///< [v_world (3), b_g (3), b_a (3)]

/// The manifold R³ × SO(3) of a pose block, perturbed on the right.
class PoseManifold final : public ceres::Manifold {
 public:
  int AmbientSize() const override { return kPoseSize; }
  int TangentSize() const override { return kPoseTangentSize; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  bool PlusJacobian(const double* x, double* jacobian) const override;
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
  bool MinusJacobian(const double* x, double* jacobian) const override;
};

/// P (7 × 6, row-major as Ceres wants) of PoseManifold at pose x.
Eigen::Matrix<double, kPoseSize, kPoseTangentSize, Eigen::RowMajor> posePlusJacobian(const double* x);

/// P⁺ (6 × 7), the pseudo-inverse of posePlusJacobian(x): ambient = tangent Jacobian · P⁺.
Eigen::Matrix<double, kPoseTangentSize, kPoseSize> posePlusJacobianPseudoInverse(const double* x);

/// Views of a pose block's position and rotation.
inline Eigen::Map<const Eigen::Vector3d> posePosition(const double* pose) { return Eigen::Map<const Eigen::Vector3d>(pose); }
inline Eigen::Map<const Eigen::Quaterniond> poseRotation(const double* pose) {
  return Eigen::Map<const Eigen::Quaterniond>(pose + 3);
}

}  // namespace quadtrack::vio
