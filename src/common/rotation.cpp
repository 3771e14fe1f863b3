#include "common/rotation.hpp"

#include <cmath>

namespace quadtrack::common {
namespace {

// Below this angle the coefficient functions of φ come from their Taylor series through
// the θ⁴ term. The first omitted term is at most θ⁶/5040 ≈ 2e-22 (relative) at θ = 1e-3.
// Above it the closed forms lose at most ~6ε/θ² ≈ 1.3e-9 (relative) to cancellation in
// (θ − sin θ)/θ³ and 1 − (θ/2)cot(θ/2); they multiply [φ]×², of size θ² = 1e-6, so the
// absolute error of the matrices stays near 1e-16 on both sides of the switch.
constexpr double kSeriesAngle = 1e-3;

// Below this |vec(q)| (half the angle) Log uses the series of 2·atan(n/w)/n.
constexpr double kLogSeriesNorm = 1e-4;

}  // namespace

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0.0, -v.z(), v.y(),  //
      v.z(), 0.0, -v.x(),   //
      -v.y(), v.x(), 0.0;
  return m;
}

Eigen::Vector3d vee(const Eigen::Matrix3d& m) {
  return 0.5 * Eigen::Vector3d(m(2, 1) - m(1, 2), m(0, 2) - m(2, 0), m(1, 0) - m(0, 1));
}

Eigen::Quaterniond expQuaternion(const Eigen::Vector3d& phi_rad) {
  const double theta = phi_rad.norm();
  // sin(θ/2)/θ = 1/2 − θ²/48 + θ⁴/3840 − …
  const double theta2 = theta * theta;
  const double k = theta < kSeriesAngle ? 0.5 - theta2 / 48.0 + theta2 * theta2 / 3840.0 : std::sin(0.5 * theta) / theta;
  const Eigen::Vector3d xyz = k * phi_rad;
  return Eigen::Quaterniond(std::cos(0.5 * theta), xyz.x(), xyz.y(), xyz.z());
}

Eigen::Matrix3d expSO3(const Eigen::Vector3d& phi_rad) {
  const double theta = phi_rad.norm();
  const double theta2 = theta * theta;
  double a = 0.0;  // sin θ / θ
  double b = 0.0;  // (1 − cos θ)/θ²
  if (theta < kSeriesAngle) {
    a = 1.0 - theta2 / 6.0 + theta2 * theta2 / 120.0;
    b = 0.5 - theta2 / 24.0 + theta2 * theta2 / 720.0;
  } else {
    const double half_sin = std::sin(0.5 * theta);
    a = std::sin(theta) / theta;
    b = 2.0 * half_sin * half_sin / theta2;  // 1 − cos θ without its cancellation
  }
  const Eigen::Matrix3d phi_x = skew(phi_rad);
  return Eigen::Matrix3d::Identity() + a * phi_x + b * phi_x * phi_x;
}

Eigen::Vector3d logQuaternion(const Eigen::Quaterniond& q) {
  Eigen::Quaterniond unit = q.normalized();
  // q and −q are one rotation; w ≥ 0 picks the angle in [0, π].
  if (unit.w() < 0.0) unit.coeffs() = -unit.coeffs();
  const Eigen::Vector3d xyz = unit.vec();
  const double n = xyz.norm();
  if (n < kLogSeriesNorm) {
    // 2·atan(n/w)/n = (2/w)(1 − x²/3 + x⁴/5 − …), x = n/w ≈ n: the x⁶/7 term is < 2e-29.
    const double w = unit.w();
    const double x2 = (n / w) * (n / w);
    return (2.0 / w) * (1.0 - x2 / 3.0 + x2 * x2 / 5.0) * xyz;
  }
  // atan2 stays well conditioned at w → 0 (angle → π), unlike acos(w).
  const double theta = 2.0 * std::atan2(n, unit.w());
  return (theta / n) * xyz;
}

Eigen::Vector3d logSO3(const Eigen::Matrix3d& R) {
  // Eigen converts with Shepperd's method (largest diagonal pivot): accurate at any angle.
  return logQuaternion(Eigen::Quaterniond(R));
}

Eigen::Matrix3d rightJacobianSO3(const Eigen::Vector3d& phi_rad) {
  const double theta = phi_rad.norm();
  const double theta2 = theta * theta;
  double b = 0.0;  // (1 − cos θ)/θ²
  double c = 0.0;  // (θ − sin θ)/θ³
  if (theta < kSeriesAngle) {
    b = 0.5 - theta2 / 24.0 + theta2 * theta2 / 720.0;
    c = 1.0 / 6.0 - theta2 / 120.0 + theta2 * theta2 / 5040.0;
  } else {
    const double half_sin = std::sin(0.5 * theta);
    b = 2.0 * half_sin * half_sin / theta2;
    c = (theta - std::sin(theta)) / (theta2 * theta);
  }
  const Eigen::Matrix3d phi_x = skew(phi_rad);
  return Eigen::Matrix3d::Identity() - b * phi_x + c * phi_x * phi_x;
}

Eigen::Matrix3d rightJacobianInverseSO3(const Eigen::Vector3d& phi_rad) {
  const double theta = phi_rad.norm();
  const double theta2 = theta * theta;
  // d = (1 − (θ/2)·cot(θ/2))/θ² = 1/12 + θ²/720 + θ⁴/30240 + …
  double d = 0.0;
  if (theta < kSeriesAngle) {
    d = 1.0 / 12.0 + theta2 / 720.0 + theta2 * theta2 / 30240.0;
  } else {
    const double half = 0.5 * theta;
    d = (1.0 - half / std::tan(half)) / theta2;
  }
  const Eigen::Matrix3d phi_x = skew(phi_rad);
  return Eigen::Matrix3d::Identity() + 0.5 * phi_x + d * phi_x * phi_x;
}

Eigen::Quaterniond integrateBodyRate(const Eigen::Quaterniond& q_world_body, const Eigen::Vector3d& omega_body_rad_s,
                                     double dt_s) {
  // A body rate acts on the right: R(t + dt) = R(t) Exp(ω dt) solves Ṙ = R [ω]× exactly.
  return (q_world_body * expQuaternion(omega_body_rad_s * dt_s)).normalized();
}

double yawOf(const Eigen::Matrix3d& R_world_body) { return std::atan2(R_world_body(1, 0), R_world_body(0, 0)); }

double yawOf(const Eigen::Quaterniond& q_world_body) {
  const Eigen::Quaterniond q = q_world_body.normalized();
  // R₁₀ = 2(xy + wz), R₀₀ = 1 − 2(y² + z²) for a unit quaternion.
  return std::atan2(2.0 * (q.x() * q.y() + q.w() * q.z()), 1.0 - 2.0 * (q.y() * q.y() + q.z() * q.z()));
}

Eigen::Quaterniond yawQuaternion(double yaw_rad) {
  return Eigen::Quaterniond(std::cos(0.5 * yaw_rad), 0.0, 0.0, std::sin(0.5 * yaw_rad));
}

Eigen::Quaterniond rotationBetween(const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
  return Eigen::Quaterniond::FromTwoVectors(from, to);
}

}  // namespace quadtrack::common
