#pragma once
// The instantaneous motion of a rigid body that an IMU senses: attitude, body rate, body
// angular acceleration and the specific force at the body origin. Both the quadrotor
// dynamics and the analytic excitation trajectory produce it, so an IMU simulated from
// either sees exactly the motion of its source.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace quadtrack::sim {

/// Attitude and the inertial quantities an IMU measures, at the body origin.
struct BodyKinematics {
  Eigen::Quaterniond q_world_body = Eigen::Quaterniond::Identity();
  Eigen::Vector3d omega_body = Eigen::Vector3d::Zero();  ///< body rate in body axes, rad/s
  Eigen::Vector3d alpha_body = Eigen::Vector3d::Zero();  ///< ω̇ in body axes, rad/s²
  /// Rᵀ(a_world − g_world) in body axes, m/s²: what an accelerometer at the origin reads.
  Eigen::Vector3d specific_force_body = Eigen::Vector3d::Zero();
};

}  // namespace quadtrack::sim
