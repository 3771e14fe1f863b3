#pragma once
// A 6-axis IMU rigidly mounted on the body at T_body_imu, with the continuous-time noise
// model of Kalibr (and of EuRoC's imu0/sensor.yaml): each axis reads the true value plus
// a bias plus white noise, and the bias is a random walk,
//   y_k = x(t_k) + b_k + n_k,   n_k ~ N(0, σ_c² · rate),   b_{k+1} = b_k + σ_b √Δt · ξ_k,
// Δt = 1/rate. The true values are the specific force and the angular rate of the IMU
// frame, including the lever arm r = p_body_imu:
//   f_imu = R_imu_body (f_body + α × r + ω × (ω × r)),   ω_imu = R_imu_body ω_body.

#include <cstdint>
#include <random>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "common/imu_sample.hpp"
#include "sim/body_kinematics.hpp"
#include "sim/rotor_vibration.hpp"

namespace quadtrack::sim {

/// Noise densities, rate and mounting of the IMU. Defaults: the Bosch BMI055 of the
/// paper's RealSense D435i.
struct ImuParameters {
  /// rad/s/√Hz; BMI055 datasheet typical rate noise density 0.014 °/s/√Hz.
  double gyroscope_noise_density = 2.44e-4;
  /// rad/s²/√Hz; not in the datasheet: chosen 1.5× EuRoC's ADIS16448 value, since a
  /// consumer MEMS part drifts more than the tactical-grade ADIS.
  double gyroscope_random_walk = 3.0e-5;
  /// m/s²/√Hz; BMI055 datasheet typical output noise density 150 µg/√Hz.
  double accelerometer_noise_density = 1.47e-3;
  /// m/s³/√Hz; not in the datasheet: chosen 1.5× EuRoC's ADIS16448 value as above.
  double accelerometer_random_walk = 4.5e-3;
  double rate_hz = 200.0;  ///< the D435i's IMU stream of the paper
  /// IMU pose in the body frame: axes aligned with FLU, 12 cm ahead of the centre of mass
  /// (the camera sits at the front of the frame).
  Eigen::Isometry3d T_body_imu = defaultBodyImu();
  Eigen::Vector3d initial_gyroscope_bias = Eigen::Vector3d::Zero();      ///< rad/s
  Eigen::Vector3d initial_accelerometer_bias = Eigen::Vector3d::Zero();  ///< m/s²
  /// The axes' sensitivities: scale factors on the diagonal, cross-axis coupling (axis
  /// misalignment) off it; a reading is M · (true value) + bias + noise. Identity: perfect.
  Eigen::Matrix3d gyroscope_sensitivity = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d accelerometer_sensitivity = Eigen::Matrix3d::Identity();
  /// False: samples are the true values plus the (constant) initial biases.
  bool noise_enabled = true;
  /// The airframe's rotor vibration the IMU feels (off by default: a bare IMU); read by
  /// ImuSimulator::sample with rotor speeds.
  RotorVibrationOptions vibration;

  /// False, with a message naming the field, for negative or non-finite densities, a
  /// non-positive rate, a T_body_imu that is not a rigid transform or a sensitivity matrix
  /// that is not finite with a positive determinant.
  bool isValid(std::string* error) const;

  /// The default mounting (identity rotation, 0.12 m along body x).
  static Eigen::Isometry3d defaultBodyImu();
};

/// One IMU reading in the IMU frame (t_ns, accel_imu specific force m/s², gyro_imu rad/s):
/// the type the datasets and the VIO read, so simulated samples pass to them unchanged.
using ImuSample = common::ImuSample;

/// The noise-free, bias-free reading of an IMU at T_body_imu on a body moving as truth.
ImuSample idealImuSample(std::int64_t t_ns, const Eigen::Isometry3d& T_body_imu, const BodyKinematics& truth);

/// Seeded IMU simulator; call sample() once per IMU period (the bias walks one Δt per call).
class ImuSimulator {
 public:
  /// parameters must satisfy isValid (checked by assert in debug builds).
  ImuSimulator(ImuParameters parameters, std::uint64_t seed);

  /// The reading at t_ns for the body motion truth (through the axes' sensitivities);
  /// advances the biases by one period.
  ImuSample sample(std::int64_t t_ns, const BodyKinematics& truth);
  /// As sample(), with the rotor vibration of parameters().vibration for the rotors at
  /// rotor_speeds (rad/s) added; its random stream is its own, so the noise stays the same.
  ImuSample sample(std::int64_t t_ns, const BodyKinematics& truth, const Eigen::Vector4d& rotor_speeds);

  /// Current gyroscope bias, rad/s (the one the next sample will carry).
  const Eigen::Vector3d& gyroscopeBias() const { return gyroscope_bias_; }
  /// Current accelerometer bias, m/s² (the one the next sample will carry).
  const Eigen::Vector3d& accelerometerBias() const { return accelerometer_bias_; }
  /// The parameters the simulator was built with.
  const ImuParameters& parameters() const { return parameters_; }

 private:
  ImuParameters parameters_;
  RotorVibration vibration_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
  Eigen::Vector3d gyroscope_bias_;
  Eigen::Vector3d accelerometer_bias_;
  // Discrete standard deviations per sample: σ_c·√rate for the white noise, σ_b·√Δt for the walk.
  double gyroscope_sigma_ = 0.0;
  double accelerometer_sigma_ = 0.0;
  double gyroscope_bias_step_sigma_ = 0.0;
  double accelerometer_bias_step_sigma_ = 0.0;
};

}  // namespace quadtrack::sim
