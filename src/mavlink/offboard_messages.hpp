#pragma once
// The companion's messages of the offboard link, from its ENU/FLU quantities (REP 103, the
// world and body of the rest of quadtrack) to the wire's NED/FRD (ned_enu.hpp): the
// setpoint stream (SET_POSITION_TARGET_LOCAL_NED), the estimate as external vision for
// PX4's EKF2 (ODOMETRY), and the commands that change the vehicle's mode or arm it.

#include <cstdint>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "mavlink/messages.hpp"
#include "mavlink/px4_modes.hpp"

namespace quadtrack::mavlink {

/// A flat setpoint in the world's ENU axes: what the companion wants flown now.
struct EnuSetpoint {
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();  ///< m
  Eigen::Vector3d v_world = Eigen::Vector3d::Zero();  ///< m/s
  Eigen::Vector3d a_world = Eigen::Vector3d::Zero();  ///< m/s², feed-forward
  double yaw_rad = 0.0;                               ///< ENU: counter-clockwise from east
  double yaw_rate_rad_s = 0.0;                        ///< ENU: positive counter-clockwise
};

/// The companion's estimate of the vehicle in ENU, body FLU.
struct EnuOdometry {
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();  ///< m, world ENU
  Eigen::Quaterniond q_world_body = Eigen::Quaterniond::Identity();
  Eigen::Vector3d v_world = Eigen::Vector3d::Zero();  ///< m/s, world ENU
  Eigen::Vector3d omega_body = Eigen::Vector3d::Zero();  ///< rad/s, FLU
};

/// SET_POSITION_TARGET_LOCAL_NED for the autopilot of `target_system`: position, velocity,
/// acceleration, yaw and yaw rate all used (type_mask 0), in MAV_FRAME_LOCAL_NED.
SetPositionTargetLocalNed setpointMessageOf(const EnuSetpoint& setpoint, std::uint32_t time_boot_ms,
                                            std::uint8_t target_system);

/// ODOMETRY as external vision: pose in the local NED frame, velocity and rates in the body
/// (FRD), covariances unknown (NaN, as the message allows), estimator type VIO.
Odometry externalVisionOf(const EnuOdometry& estimate, std::uint64_t time_usec);

/// COMMAND_LONG DO_SET_MODE to a PX4 custom mode, for the autopilot of `target_system`.
CommandLong setModeCommand(Px4MainMode main, Px4AutoMode sub, std::uint8_t target_system);

/// COMMAND_LONG COMPONENT_ARM_DISARM (param1 1: arm, 0: disarm).
CommandLong armCommand(bool arm, std::uint8_t target_system);

}  // namespace quadtrack::mavlink
