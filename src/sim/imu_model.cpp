#include "sim/imu_model.hpp"

#include <cassert>
#include <cmath>

#include "common/random_draws.hpp"
#include "common/validation.hpp"

namespace quadtrack::sim {
namespace {

using common::reportInvalid;

// A rotation to working precision: orthonormal columns (to 1e-9, far above the rounding of
// a matrix built from angles or read from YAML with ~16 digits) and determinant +1.
bool isRotation(const Eigen::Matrix3d& R) {
  return R.allFinite() && (R.transpose() * R - Eigen::Matrix3d::Identity()).norm() < 1e-9 &&
         std::abs(R.determinant() - 1.0) < 1e-9;
}

}  // namespace

Eigen::Isometry3d ImuParameters::defaultBodyImu() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = Eigen::Vector3d(0.12, 0.0, 0.0);
  return T;
}

bool ImuParameters::isValid(std::string* error) const {
  if (!common::isNonNegativeFinite(gyroscope_noise_density))
    return reportInvalid(error, "gyroscope_noise_density must be finite and >= 0");
  if (!common::isNonNegativeFinite(gyroscope_random_walk))
    return reportInvalid(error, "gyroscope_random_walk must be finite and >= 0");
  if (!common::isNonNegativeFinite(accelerometer_noise_density))
    return reportInvalid(error, "accelerometer_noise_density must be finite and >= 0");
  if (!common::isNonNegativeFinite(accelerometer_random_walk))
    return reportInvalid(error, "accelerometer_random_walk must be finite and >= 0");
  if (!std::isfinite(rate_hz) || rate_hz <= 0.0) return reportInvalid(error, "rate_hz must be finite and > 0");
  if (!isRotation(T_body_imu.linear())) return reportInvalid(error, "T_body_imu rotation must be orthonormal with det +1");
  if (!T_body_imu.translation().allFinite()) return reportInvalid(error, "T_body_imu translation must be finite");
  const Eigen::Vector4d last_row = T_body_imu.matrix().row(3).transpose();
  if (last_row != Eigen::Vector4d(0.0, 0.0, 0.0, 1.0)) return reportInvalid(error, "T_body_imu last row must be [0 0 0 1]");
  if (!initial_gyroscope_bias.allFinite()) return reportInvalid(error, "initial_gyroscope_bias must be finite");
  if (!initial_accelerometer_bias.allFinite()) return reportInvalid(error, "initial_accelerometer_bias must be finite");
  for (const Eigen::Matrix3d* M : {&gyroscope_sensitivity, &accelerometer_sensitivity}) {
    if (!M->allFinite() || !(M->determinant() > 0.0)) {
      return reportInvalid(error, M == &gyroscope_sensitivity ? "gyroscope_sensitivity must be finite with det > 0"
                                                              : "accelerometer_sensitivity must be finite with det > 0");
    }
  }
  std::string why;
  if (!vibration.isValid(&why)) return reportInvalid(error, "vibration: " + why);
  return true;
}

ImuSample idealImuSample(std::int64_t t_ns, const Eigen::Isometry3d& T_body_imu, const BodyKinematics& truth) {
  const Eigen::Matrix3d R_imu_body = T_body_imu.linear().transpose();
  const Eigen::Vector3d& r = T_body_imu.translation();
  const Eigen::Vector3d& w = truth.omega_body;
  // p_imu = p + R r, so p̈_imu = p̈ + R(α × r + ω × (ω × r)) with body-axis ω, α.
  const Eigen::Vector3d f_body_at_imu = truth.specific_force_body + truth.alpha_body.cross(r) + w.cross(w.cross(r));
  ImuSample s;
  s.t_ns = t_ns;
  s.accel_imu = R_imu_body * f_body_at_imu;
  s.gyro_imu = R_imu_body * w;
  return s;
}

ImuSimulator::ImuSimulator(ImuParameters parameters, std::uint64_t seed)
    : parameters_(std::move(parameters)),
      vibration_(parameters_.vibration, seed ^ 0x5bd1e9955bd1e995ULL),
      rng_(seed),
      gyroscope_bias_(parameters_.initial_gyroscope_bias),
      accelerometer_bias_(parameters_.initial_accelerometer_bias) {
  assert(parameters_.isValid(nullptr));
  const double sqrt_rate = std::sqrt(parameters_.rate_hz);
  const double sqrt_dt = 1.0 / sqrt_rate;
  gyroscope_sigma_ = parameters_.gyroscope_noise_density * sqrt_rate;
  accelerometer_sigma_ = parameters_.accelerometer_noise_density * sqrt_rate;
  gyroscope_bias_step_sigma_ = parameters_.gyroscope_random_walk * sqrt_dt;
  accelerometer_bias_step_sigma_ = parameters_.accelerometer_random_walk * sqrt_dt;
}

ImuSample ImuSimulator::sample(std::int64_t t_ns, const BodyKinematics& truth) {
  ImuSample s = idealImuSample(t_ns, parameters_.T_body_imu, truth);
  s.gyro_imu = parameters_.gyroscope_sensitivity * s.gyro_imu + gyroscope_bias_;
  s.accel_imu = parameters_.accelerometer_sensitivity * s.accel_imu + accelerometer_bias_;
  if (!parameters_.noise_enabled) return s;
  // Always the same 12 draws per sample, so that one noise source's parameters never shift
  // another's random stream.
  s.gyro_imu += gyroscope_sigma_ * common::standardNormal3(rng_, normal_);
  s.accel_imu += accelerometer_sigma_ * common::standardNormal3(rng_, normal_);
  gyroscope_bias_ += gyroscope_bias_step_sigma_ * common::standardNormal3(rng_, normal_);
  accelerometer_bias_ += accelerometer_bias_step_sigma_ * common::standardNormal3(rng_, normal_);
  return s;
}

ImuSample ImuSimulator::sample(std::int64_t t_ns, const BodyKinematics& truth, const Eigen::Vector4d& rotor_speeds) {
  ImuSample s = sample(t_ns, truth);
  const VibrationSample shake = vibration_.sample(t_ns, rotor_speeds);
  s.accel_imu += shake.accel_imu;
  s.gyro_imu += shake.gyro_imu;
  return s;
}

}  // namespace quadtrack::sim
