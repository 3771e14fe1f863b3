#include "mavlink/offboard_messages.hpp"

#include <limits>

#include "mavlink/ned_enu.hpp"

namespace quadtrack::mavlink {
namespace {

CommandLong commandFor(std::uint16_t id, std::uint8_t target_system, float p1, float p2 = 0, float p3 = 0) {
  CommandLong command;
  command.target_system = target_system;
  command.target_component = kCompIdAutopilot;
  command.command = id;
  command.param1 = p1;
  command.param2 = p2;
  command.param3 = p3;
  return command;
}

}  // namespace

SetPositionTargetLocalNed setpointMessageOf(const EnuSetpoint& setpoint, std::uint32_t time_boot_ms,
                                            std::uint8_t target_system) {
  SetPositionTargetLocalNed message;
  message.time_boot_ms = time_boot_ms;
  message.target_system = target_system;
  message.target_component = kCompIdAutopilot;
  message.coordinate_frame = kFrameLocalNed;
  const Eigen::Vector3d p = nedFromEnu(setpoint.p_world);
  const Eigen::Vector3d v = nedFromEnu(setpoint.v_world);
  const Eigen::Vector3d a = nedFromEnu(setpoint.a_world);
  message.x = static_cast<float>(p.x()), message.y = static_cast<float>(p.y()), message.z = static_cast<float>(p.z());
  message.vx = static_cast<float>(v.x()), message.vy = static_cast<float>(v.y()), message.vz = static_cast<float>(v.z());
  message.afx = static_cast<float>(a.x()), message.afy = static_cast<float>(a.y()), message.afz = static_cast<float>(a.z());
  message.yaw = static_cast<float>(yawNedFromEnu(setpoint.yaw_rad));
  message.yaw_rate = static_cast<float>(yawRateNedFromEnu(setpoint.yaw_rate_rad_s));
  message.type_mask = 0;  // position, velocity, acceleration, yaw and yaw rate all used
  return message;
}

Odometry externalVisionOf(const EnuOdometry& estimate, std::uint64_t time_usec) {
  Odometry odometry;
  odometry.time_usec = time_usec;
  odometry.frame_id = kFrameLocalNed;
  odometry.child_frame_id = kFrameBodyFrd;
  const Eigen::Vector3d p = nedFromEnu(estimate.p_world);
  const Eigen::Quaterniond q = nedFrdFromEnuFlu(estimate.q_world_body);
  const Eigen::Vector3d v_body = frdFromFlu(estimate.q_world_body.conjugate() * estimate.v_world);
  const Eigen::Vector3d omega = frdFromFlu(estimate.omega_body);
  odometry.x = static_cast<float>(p.x()), odometry.y = static_cast<float>(p.y()), odometry.z = static_cast<float>(p.z());
  odometry.q = {static_cast<float>(q.w()), static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z())};
  odometry.vx = static_cast<float>(v_body.x()), odometry.vy = static_cast<float>(v_body.y()), odometry.vz = static_cast<float>(v_body.z());
  odometry.rollspeed = static_cast<float>(omega.x()), odometry.pitchspeed = static_cast<float>(omega.y());
  odometry.yawspeed = static_cast<float>(omega.z());
  odometry.pose_covariance[0] = std::numeric_limits<float>::quiet_NaN();  // unknown, as the message allows
  odometry.velocity_covariance[0] = std::numeric_limits<float>::quiet_NaN();
  odometry.estimator_type = kEstimatorTypeVio;
  return odometry;
}

CommandLong setModeCommand(Px4MainMode main, Px4AutoMode sub, std::uint8_t target_system) {
  return commandFor(kCmdDoSetMode, target_system, kModeFlagCustomModeEnabled, static_cast<float>(main), static_cast<float>(sub));
}

CommandLong armCommand(bool arm, std::uint8_t target_system) {
  return commandFor(kCmdComponentArmDisarm, target_system, arm ? 1.0f : 0.0f);
}

}  // namespace quadtrack::mavlink
