#include "sim/rotor_vibration.hpp"

#include <cmath>
#include <random>
#include <stdexcept>

#include "common/random_draws.hpp"
#include "common/validation.hpp"

namespace quadtrack::sim {
namespace {

// A direction uniform on the sphere (normalised Gaussian draws, in a fixed order).
Eigen::Vector3d randomDirection(std::mt19937_64* rng) {
  const Eigen::Vector3d d = common::standardNormal3(*rng);
  return d.norm() > 1e-12 ? Eigen::Vector3d(d.normalized()) : Eigen::Vector3d::UnitZ();
}

}  // namespace

bool RotorVibrationOptions::isValid(std::string* error) const {
  using common::reportInvalid;
  if (!std::isfinite(acceleration_rms) || acceleration_rms < 0.0) {
    return reportInvalid(error, "vibration_acceleration must be finite and >= 0 (m/s² RMS)");
  }
  if (!std::isfinite(angular_rate_rms) || angular_rate_rms < 0.0) {
    return reportInvalid(error, "vibration_angular_rate must be finite and >= 0 (rad/s RMS)");
  }
  if (enabled() && (!std::isfinite(hover_rotor_speed) || !(hover_rotor_speed > 0.0))) {
    return reportInvalid(error, "hover_rotor_speed must be finite and > 0 (rad/s)");
  }
  return true;
}

RotorVibration::RotorVibration(const RotorVibrationOptions& options, std::uint64_t seed) : options_(options) {
  std::string error;
  if (!options.isValid(&error)) throw std::invalid_argument("rotor vibration: " + error);
  if (!options.enabled()) return;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> angle(0.0, 2.0 * M_PI);
  for (int i = 0; i < 4; ++i) {
    accel_direction_[i] = randomDirection(&rng);
    gyro_direction_[i] = randomDirection(&rng);
    phase_[i] = angle(rng);
  }
}

VibrationSample RotorVibration::sample(std::int64_t t_ns, const Eigen::Vector4d& rotor_speeds) {
  if (!options_.enabled()) return {};
  if (started_) phase_ += 0.5 * (last_speeds_ + rotor_speeds) * (static_cast<double>(t_ns - last_t_ns_) * 1e-9);
  started_ = true;
  last_t_ns_ = t_ns;
  last_speeds_ = rotor_speeds;
  // Kept in [0, 2π) so that hours of flight lose no precision in sin().
  for (int i = 0; i < 4; ++i) phase_[i] = std::fmod(phase_[i], 2.0 * M_PI);
  const double accel_amplitude = options_.acceleration_rms / std::sqrt(2.0);
  const double gyro_amplitude = options_.angular_rate_rms / std::sqrt(2.0);
  VibrationSample v;
  for (int i = 0; i < 4; ++i) {
    const double ratio = rotor_speeds[i] / options_.hover_rotor_speed;
    const double shake = ratio * ratio * std::sin(phase_[i]);
    v.accel_imu += accel_amplitude * shake * accel_direction_[i];
    v.gyro_imu += gyro_amplitude * shake * gyro_direction_[i];
  }
  return v;
}

}  // namespace quadtrack::sim
