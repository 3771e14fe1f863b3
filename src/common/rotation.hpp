#pragma once
// SO(3) helpers on Eigen for rotation vectors φ (axis · angle, rad): the skew matrix, the
// exponential and logarithm maps (as unit quaternions and as matrices), the right Jacobian
// and its inverse, exact integration of a constant body rate, and the yaw of a rotation.
// Every map is evaluated without loss of accuracy near φ = 0 (Taylor series below a small
// angle, see rotation.cpp) and the logarithm stays well conditioned up to an angle of π.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace quadtrack::common {

/// The skew-symmetric matrix [v]× with [v]× w = v × w.
Eigen::Matrix3d skew(const Eigen::Vector3d& v);

/// The vector of the skew-symmetric part of m, vee(½(m − mᵀ)); vee(skew(v)) = v.
Eigen::Vector3d vee(const Eigen::Matrix3d& m);

/// Exp(φ) as a unit quaternion: rotation by |φ| about φ/|φ|; the identity for φ = 0.
Eigen::Quaterniond expQuaternion(const Eigen::Vector3d& phi_rad);

/// Exp(φ) as a rotation matrix (Rodrigues' formula).
Eigen::Matrix3d expSO3(const Eigen::Vector3d& phi_rad);

/// Log(q): the rotation vector of q with angle in [0, π]; q is normalised first, and q, −q
/// give the same result. At exactly π the axis sign follows q's vector part.
Eigen::Vector3d logQuaternion(const Eigen::Quaterniond& q);

/// Log(R) for a rotation matrix R, angle in [0, π].
Eigen::Vector3d logSO3(const Eigen::Matrix3d& R);

/// Right Jacobian J_r(φ): Exp(φ + δ) ≈ Exp(φ) Exp(J_r(φ) δ) for small δ.
Eigen::Matrix3d rightJacobianSO3(const Eigen::Vector3d& phi_rad);

/// J_r(φ)⁻¹ in closed form, for |φ| < 2π (singular at 2π).
Eigen::Matrix3d rightJacobianInverseSO3(const Eigen::Vector3d& phi_rad);

/// q_world_body after dt_s seconds at the constant body rate omega_body_rad_s:
/// q ⊗ Exp(ω dt), exact for a constant rate, renormalised.
Eigen::Quaterniond integrateBodyRate(const Eigen::Quaterniond& q_world_body, const Eigen::Vector3d& omega_body_rad_s,
                                     double dt_s);

/// Yaw of R_world_body (Z-Y-X Euler convention): the heading of the body x axis projected
/// onto the world xy plane, atan2(R₁₀, R₀₀) in (−π, π].
double yawOf(const Eigen::Matrix3d& R_world_body);

/// Yaw of q_world_body, as yawOf(q.toRotationMatrix()) without forming the matrix.
double yawOf(const Eigen::Quaterniond& q_world_body);

/// The rotation by yaw_rad about the world z axis.
Eigen::Quaterniond yawQuaternion(double yaw_rad);

/// The smallest rotation taking the direction of `from` to that of `to` (Eigen's
/// Quaternion::FromTwoVectors, instantiated once here: its SVD fallback for opposite vectors
/// costs seconds of compile time in every file that calls it).
Eigen::Quaterniond rotationBetween(const Eigen::Vector3d& from, const Eigen::Vector3d& to);

}  // namespace quadtrack::common
