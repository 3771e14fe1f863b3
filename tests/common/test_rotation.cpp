#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "common/rotation.hpp"
#include "support/numeric_constants.hpp"

namespace quadtrack::common {
namespace {

using test::kEps;
using test::kPi;

// Round-trip tolerance: each map is O(20) flops on values of size ≤ π, each adding a
// relative error ε, so 100ε·(1 + θ) bounds the error with margin.
double roundTripTolerance(double theta) { return 100.0 * kEps * (1.0 + theta); }

// Rotation vectors that exercise every branch: zero, inside the series (θ < 1e-3), both
// sides of the switch, generic, and close to and at π.
std::vector<Eigen::Vector3d> testVectors() {
  const Eigen::Vector3d axis = Eigen::Vector3d(0.3, -0.8, 0.52).normalized();
  std::vector<Eigen::Vector3d> out;
  for (double theta : {0.0, 1e-12, 1e-7, 1e-4, 1e-3 * (1.0 - 1e-9), 1e-3 * (1.0 + 1e-9), 0.2, 1.0, 2.5, kPi - 1e-6,
                       kPi - 1e-12}) {
    out.push_back(theta * axis);
  }
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.8, 1.8);  // |φ| up to √3·1.8 ≈ 3.1 < π
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector3d phi(u(rng), u(rng), u(rng));
    if (phi.norm() < kPi) out.push_back(phi);
  }
  return out;
}

TEST(Skew, MatchesCrossProductAndVeeInvertsIt) {
  const Eigen::Vector3d v(0.3, -1.2, 2.0);
  const Eigen::Vector3d w(-0.7, 0.4, 1.1);
  EXPECT_LT((skew(v) * w - v.cross(w)).norm(), 4.0 * kEps * v.norm() * w.norm());
  EXPECT_EQ(vee(skew(v)), v);
  EXPECT_EQ(skew(v).transpose(), -skew(v));
}

TEST(ExpSo3, MatrixAndQuaternionAgreeAndAreRotations) {
  for (const Eigen::Vector3d& phi : testVectors()) {
    const Eigen::Matrix3d R = expSO3(phi);
    const Eigen::Quaterniond q = expQuaternion(phi);
    const double tol = roundTripTolerance(phi.norm());
    EXPECT_NEAR(q.norm(), 1.0, tol);
    EXPECT_LT((R - q.toRotationMatrix()).norm(), tol) << phi.transpose();
    EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), tol);
    EXPECT_NEAR(R.determinant(), 1.0, tol);
    // The axis is fixed by its own rotation.
    EXPECT_LT((R * phi - phi).norm(), tol * (1.0 + phi.norm()));
  }
}

TEST(ExpSo3, MatchesEigenAngleAxis) {
  for (const Eigen::Vector3d& phi : testVectors()) {
    if (phi.norm() == 0.0) continue;
    const Eigen::Matrix3d expected = Eigen::AngleAxisd(phi.norm(), phi.normalized()).toRotationMatrix();
    EXPECT_LT((expSO3(phi) - expected).norm(), roundTripTolerance(phi.norm())) << phi.transpose();
  }
}

TEST(LogSo3, InvertsExpAtEveryAngle) {
  for (const Eigen::Vector3d& phi : testVectors()) {
    const double tol = roundTripTolerance(phi.norm());
    EXPECT_LT((logQuaternion(expQuaternion(phi)) - phi).norm(), tol) << phi.transpose();
    // Near π the matrix loses ~ε/|π − θ| of axis information in its off-diagonal terms;
    // Shepperd's conversion keeps the angle, so compare as rotations.
    const Eigen::Vector3d back = logSO3(expSO3(phi));
    EXPECT_LT((expSO3(back) - expSO3(phi)).norm(), tol);
    EXPECT_NEAR(back.norm(), phi.norm(), tol);
  }
}

TEST(LogSo3, HandlesNegatedQuaternionAndExactPi) {
  const Eigen::Vector3d phi(0.4, -0.2, 0.9);
  const Eigen::Quaterniond q = expQuaternion(phi);
  Eigen::Quaterniond minus_q = q;
  minus_q.coeffs() = -q.coeffs();
  EXPECT_LT((logQuaternion(minus_q) - phi).norm(), roundTripTolerance(1.0));
  // A half turn about z: w = 0 exactly; the angle must be π, not NaN.
  const Eigen::Quaterniond half_turn(0.0, 0.0, 0.0, 1.0);
  const Eigen::Vector3d log_half = logQuaternion(half_turn);
  EXPECT_NEAR(log_half.z(), kPi, 4.0 * kEps);
  EXPECT_EQ(log_half.x(), 0.0);
  const Eigen::Matrix3d R_half = Eigen::Vector3d(-1.0, -1.0, 1.0).asDiagonal();
  EXPECT_NEAR(logSO3(R_half).norm(), kPi, 4.0 * kEps);
  // Non-unit input is normalised first.
  Eigen::Quaterniond scaled = q;
  scaled.coeffs() *= 3.0;
  EXPECT_LT((logQuaternion(scaled) - phi).norm(), roundTripTolerance(1.0));
}

TEST(LogSo3, IdentityIsZero) {
  EXPECT_EQ(logQuaternion(Eigen::Quaterniond::Identity()), Eigen::Vector3d::Zero());
  EXPECT_EQ(logSO3(Eigen::Matrix3d::Identity()), Eigen::Vector3d::Zero());
}

// Central difference of δ ↦ Log(Exp(φ)ᵀ Exp(φ + δ)) at δ = 0 with step h: the truncation
// is h²/6 times a third derivative of order one, ≈ 2e-11 at h = 1e-5, and the rounding
// ε/h ≈ 2e-11; 1e-9 bounds both with a margin.
Eigen::Matrix3d numericRightJacobian(const Eigen::Vector3d& phi) {
  constexpr double h = 1e-5;
  const Eigen::Matrix3d R_inv = expSO3(phi).transpose();
  Eigen::Matrix3d J;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d d = h * Eigen::Vector3d::Unit(i);
    J.col(i) = (logSO3(R_inv * expSO3(phi + d)) - logSO3(R_inv * expSO3(phi - d))) / (2.0 * h);
  }
  return J;
}

TEST(RightJacobian, MatchesFiniteDifferences) {
  for (const Eigen::Vector3d& phi : testVectors()) {
    if (phi.norm() > 3.0) continue;  // Log's branch cut at π would break the difference
    EXPECT_LT((rightJacobianSO3(phi) - numericRightJacobian(phi)).norm(), 1e-9) << phi.transpose();
  }
}

TEST(RightJacobian, InverseIsInverse) {
  for (const Eigen::Vector3d& phi : testVectors()) {
    const Eigen::Matrix3d product = rightJacobianInverseSO3(phi) * rightJacobianSO3(phi);
    // J_r⁻¹ grows like 1/(2π − θ); up to θ ≈ π its entries stay below ~3.
    EXPECT_LT((product - Eigen::Matrix3d::Identity()).norm(), 1e3 * kEps) << phi.transpose();
  }
}

TEST(RightJacobian, IsIdentityAtZero) {
  EXPECT_EQ(rightJacobianSO3(Eigen::Vector3d::Zero()), Eigen::Matrix3d::Identity());
  EXPECT_EQ(rightJacobianInverseSO3(Eigen::Vector3d::Zero()), Eigen::Matrix3d::Identity());
}

// q̇ = ½ q ⊗ (0, ω) integrated by classical RK4 as an independent reference.
Eigen::Quaterniond rk4Quaternion(Eigen::Quaterniond q, const Eigen::Vector3d& omega, double dt, int steps) {
  auto f = [&omega](const Eigen::Vector4d& c) {
    const Eigen::Quaterniond qc(c(3), c(0), c(1), c(2));
    return Eigen::Vector4d(0.5 * (qc * Eigen::Quaterniond(0.0, omega.x(), omega.y(), omega.z())).coeffs());
  };
  Eigen::Vector4d c = q.coeffs();
  const double h = dt / steps;
  for (int i = 0; i < steps; ++i) {
    const Eigen::Vector4d k1 = f(c);
    const Eigen::Vector4d k2 = f(c + 0.5 * h * k1);
    const Eigen::Vector4d k3 = f(c + 0.5 * h * k2);
    const Eigen::Vector4d k4 = f(c + h * k3);
    c += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  return Eigen::Quaterniond(c(3), c(0), c(1), c(2));
}

TEST(IntegrateBodyRate, IsExactForConstantRate) {
  const Eigen::Quaterniond q0 = expQuaternion(Eigen::Vector3d(0.3, -0.5, 1.2));
  const Eigen::Vector3d omega(1.1, -0.4, 2.3);  // rad/s
  const double dt = 0.8;
  const Eigen::Quaterniond exact = integrateBodyRate(q0, omega, dt);
  // RK4 with h = 1e-3 and |ω| ≈ 2.6 rad/s: global error ≈ T·(|ω|h/2)⁴/120 ≈ 2e-14.
  const Eigen::Quaterniond reference = rk4Quaternion(q0, omega, dt, 800);
  EXPECT_LT(exact.angularDistance(reference), 1e-12);
  // Splitting the interval changes nothing beyond rounding (Exp(a)Exp(a) = Exp(2a)).
  Eigen::Quaterniond stepped = q0;
  for (int i = 0; i < 100; ++i) stepped = integrateBodyRate(stepped, omega, dt / 100.0);
  EXPECT_LT(stepped.angularDistance(exact), 1e-13);
  EXPECT_NEAR(exact.norm(), 1.0, 4.0 * kEps);
}

TEST(Yaw, ReadsTheZyxYaw) {
  for (double yaw : {0.0, 0.4, -2.0, 3.0, kPi}) {
    for (double pitch : {0.0, 0.3, -1.2}) {
      for (double roll : {0.0, -0.5, 2.0}) {
        const Eigen::Quaterniond q = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                                     Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                                     Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX());
        // atan2 of terms of size cos(pitch) ≥ 0.36: ~ε/0.36 relative, 1e-14 with margin.
        EXPECT_NEAR(std::remainder(yawOf(q) - yaw, 2.0 * kPi), 0.0, 1e-14);
        EXPECT_NEAR(std::remainder(yawOf(q.toRotationMatrix()) - yaw, 2.0 * kPi), 0.0, 1e-14);
      }
    }
  }
}

TEST(Yaw, YawQuaternionRoundTrips) {
  for (double yaw : {-3.0, -0.1, 0.0, 1.0, 2.9}) {
    const Eigen::Quaterniond q = yawQuaternion(yaw);
    EXPECT_NEAR(yawOf(q), yaw, 4.0 * kEps);
    EXPECT_LT((q * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitZ()).norm(), 4.0 * kEps);
  }
}

}  // namespace
}  // namespace quadtrack::common
