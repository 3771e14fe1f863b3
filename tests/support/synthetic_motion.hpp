#pragma once
// A smooth 3D motion with rotation about all axes, its states and the exact IMU readings it
// produces: the ground truth of the VIO's preintegration and initialisation tests.

#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "common/imu_sample.hpp"
#include "common/rotation.hpp"
#include "vio/imu_preintegration.hpp"

namespace quadtrack::test {

/// Gravity in the world frame (z up), m/s².
inline const Eigen::Vector3d kGravityWorld(0.0, 0.0, -9.81);

/// p(t), R(t) as sums of sinusoids; velocity and acceleration analytic, body rate by a
/// central difference of R (error O(h²) ≈ 1e-11 rad/s).
struct SyntheticMotion {
  Eigen::Vector3d position(double t) const { return {std::sin(t), 0.5 * std::cos(2.0 * t), 0.3 * std::sin(0.7 * t)}; }
  Eigen::Vector3d velocity(double t) const { return {std::cos(t), -std::sin(2.0 * t), 0.3 * 0.7 * std::cos(0.7 * t)}; }
  Eigen::Vector3d acceleration(double t) const {
    return {-std::sin(t), -2.0 * std::cos(2.0 * t), -0.3 * 0.49 * std::sin(0.7 * t)};
  }
  Eigen::Matrix3d rotation(double t) const {
    return common::expSO3(Eigen::Vector3d(0.2 * std::sin(t), 0.3 * std::cos(0.5 * t), 0.4 * t));
  }
  Eigen::Vector3d bodyRate(double t) const {
    const double h = 1e-5;
    return common::logSO3(rotation(t - h).transpose() * rotation(t + h)) / (2.0 * h);
  }
  /// The state at t (biases as given).
  vio::NavState state(double t, const vio::ImuBias& bias = {}) const {
    vio::NavState s;
    s.p_world_body = position(t);
    s.q_world_body = Eigen::Quaterniond(rotation(t));
    s.v_world = velocity(t);
    s.bias = bias;
    return s;
  }
  /// The noise-free IMU reading at t, biased by `bias`.
  common::ImuSample sample(double t, const vio::ImuBias& bias = {}) const {
    common::ImuSample s;
    s.t_ns = std::llround(t * 1e9);
    s.gyro_imu = bodyRate(t) + bias.gyroscope;
    s.accel_imu = rotation(t).transpose() * (acceleration(t) - kGravityWorld) + bias.accelerometer;
    return s;
  }
};

}  // namespace quadtrack::test
