#pragma once
// The value types at the control module's boundary: the flat outputs a trajectory asks for
// at one instant (position and its derivatives up to jerk, yaw and yaw rate), the vehicle
// state the controllers feed back on, and the command they hand to the attitude loop.
// Frames as everywhere: world ENU, body FLU.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace quadtrack::control {

/// Desired flat outputs at one instant; zero (hover at the origin, yaw 0) by default.
struct FlatReference {
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();  ///< m
  Eigen::Vector3d v_world = Eigen::Vector3d::Zero();  ///< m/s
  Eigen::Vector3d a_world = Eigen::Vector3d::Zero();  ///< m/s²
  Eigen::Vector3d j_world = Eigen::Vector3d::Zero();  ///< jerk, m/s³
  double yaw_rad = 0.0;         ///< heading (Z-Y-X yaw, as common::yawOf)
  double yaw_rate_rad_s = 0.0;  ///< its time derivative
};

/// The (estimated) state the controllers feed back on.
struct VehicleState {
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();  ///< m
  Eigen::Vector3d v_world = Eigen::Vector3d::Zero();  ///< m/s
  Eigen::Quaterniond q_world_body = Eigen::Quaterniond::Identity();
  Eigen::Vector3d omega_body = Eigen::Vector3d::Zero();  ///< body rate, rad/s
};

/// Collective thrust and attitude for the attitude loop, field for field what
/// sim::AttitudeSetpoint (and PX4's attitude setpoint) takes, plus what the limits did.
struct ControlCommand {
  double collective_thrust_n = 0.0;  ///< along body +z, N
  Eigen::Quaterniond q_world_body_desired = Eigen::Quaterniond::Identity();
  /// Body rate of the desired attitude along the reference, in desired body axes, rad/s.
  Eigen::Vector3d omega_body_feedforward = Eigen::Vector3d::Zero();
  bool thrust_limited = false;  ///< a thrust bound cut the demand
  bool tilt_limited = false;    ///< the tilt bound cut the horizontal force
  bool valid = false;           ///< false: an input was non-finite and this is the safe hover
};

}  // namespace quadtrack::control
