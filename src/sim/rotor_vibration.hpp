#pragma once
// The airframe's vibration from its rotors, as a rigidly mounted IMU feels it. Each rotor's
// residual imbalance shakes the frame at the rotor's own rotation frequency, with a force
// that grows as the square of its speed; each rotor shakes along its own fixed direction
// (drawn once from the seed). The four rotors turn at nearly equal speeds, so their sum
// beats: a narrow band around the rotor frequency. The IMU samples it without an
// anti-aliasing filter, so at 200 Hz a 60-160 Hz band folds below Nyquist, as it does on a
// real quadrotor (EuRoC V1_01 shows about 1.3 m/s² and 0.1 rad/s with the rotors turning).
//
//   a_vib(t) = Σ_i A_a (ω_i/ω_hover)² sin(φ_i(t) + θ_i) u_i,   φ_i(t) = ∫ ω_i dt,
//
// and the same for the rate with A_g and directions v_i. With independent phases the RMS of
// |a_vib| at hover is √2 · A_a, so A_a = acceleration_rms / √2.

#include <array>
#include <cstdint>
#include <string>

#include <Eigen/Core>

namespace quadtrack::sim {

/// Strength of the rotor vibration; zero RMS (the default: a bare IMU) turns it off.
struct RotorVibrationOptions {
  double acceleration_rms = 0.0;  ///< m/s², RMS of the vibration's norm at hover speed
  double angular_rate_rms = 0.0;  ///< rad/s, RMS of the vibration's norm at hover speed
  double hover_rotor_speed = 0.0; ///< rad/s at which the RMS values hold (> 0 when either is)

  /// Whether there is any vibration to simulate.
  bool enabled() const { return acceleration_rms > 0.0 || angular_rate_rms > 0.0; }
  /// False, with a message naming the field, for negative or non-finite RMS values, or a
  /// non-positive hover speed with vibration on.
  bool isValid(std::string* error) const;
};

/// The vibration's contribution to one IMU reading, in the IMU frame.
struct VibrationSample {
  Eigen::Vector3d accel_imu = Eigen::Vector3d::Zero();  ///< m/s²
  Eigen::Vector3d gyro_imu = Eigen::Vector3d::Zero();   ///< rad/s
};

/// Seeded rotor-vibration generator; call sample() at the IMU's ticks, in time order.
class RotorVibration {
 public:
  /// options must satisfy isValid (throws std::invalid_argument with its message otherwise).
  RotorVibration(const RotorVibrationOptions& options, std::uint64_t seed);

  /// The vibration at t_ns with the rotors at rotor_speeds (rad/s): each phase advances by
  /// the trapezoidal integral of its rotor's speed since the previous call.
  VibrationSample sample(std::int64_t t_ns, const Eigen::Vector4d& rotor_speeds);

 private:
  RotorVibrationOptions options_;
  std::array<Eigen::Vector3d, 4> accel_direction_;  ///< u_i, unit
  std::array<Eigen::Vector3d, 4> gyro_direction_;   ///< v_i, unit
  Eigen::Vector4d phase_ = Eigen::Vector4d::Zero();  ///< φ_i + θ_i, rad
  Eigen::Vector4d last_speeds_ = Eigen::Vector4d::Zero();
  std::int64_t last_t_ns_ = 0;
  bool started_ = false;
};

}  // namespace quadtrack::sim
