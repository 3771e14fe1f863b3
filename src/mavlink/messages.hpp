#pragma once
// The messages quadtrack sends and receives, one plain struct each, with the field names
// and units of common.xml (NED/FRD frames as on the wire; see ned_enu.hpp). Each struct
// names its fields to the codec through visitFields, whose names must be the XML's: the
// layout (offsets, order) comes from message_catalog.cpp, never from the struct.

#include <array>
#include <cstdint>

namespace quadtrack::mavlink {

// Values of common.xml's enums used by the offboard link.
inline constexpr std::uint8_t kMavTypeQuadrotor = 2;            ///< MAV_TYPE_QUADROTOR
inline constexpr std::uint8_t kMavTypeGcs = 6;                  ///< MAV_TYPE_GCS
inline constexpr std::uint8_t kMavTypeOnboardController = 18;   ///< MAV_TYPE_ONBOARD_CONTROLLER
inline constexpr std::uint8_t kMavAutopilotPx4 = 12;            ///< MAV_AUTOPILOT_PX4
inline constexpr std::uint8_t kMavAutopilotInvalid = 8;         ///< MAV_AUTOPILOT_INVALID
inline constexpr std::uint8_t kModeFlagCustomModeEnabled = 1;   ///< MAV_MODE_FLAG_CUSTOM_MODE_ENABLED
inline constexpr std::uint8_t kModeFlagSafetyArmed = 128;       ///< MAV_MODE_FLAG_SAFETY_ARMED
inline constexpr std::uint8_t kMavStateStandby = 3;             ///< MAV_STATE_STANDBY
inline constexpr std::uint8_t kMavStateActive = 4;              ///< MAV_STATE_ACTIVE
inline constexpr std::uint16_t kCmdComponentArmDisarm = 400;    ///< MAV_CMD_COMPONENT_ARM_DISARM
inline constexpr std::uint16_t kCmdDoSetMode = 176;             ///< MAV_CMD_DO_SET_MODE
inline constexpr std::uint16_t kCmdNavLand = 21;                ///< MAV_CMD_NAV_LAND
inline constexpr std::uint8_t kResultAccepted = 0;              ///< MAV_RESULT_ACCEPTED
inline constexpr std::uint8_t kResultTemporarilyRejected = 1;   ///< MAV_RESULT_TEMPORARILY_REJECTED
inline constexpr std::uint8_t kResultDenied = 2;                ///< MAV_RESULT_DENIED
inline constexpr std::uint8_t kResultUnsupported = 3;           ///< MAV_RESULT_UNSUPPORTED
inline constexpr std::uint8_t kResultFailed = 4;                ///< MAV_RESULT_FAILED
inline constexpr std::uint8_t kFrameLocalNed = 1;               ///< MAV_FRAME_LOCAL_NED
inline constexpr std::uint8_t kFrameBodyFrd = 12;               ///< MAV_FRAME_BODY_FRD
inline constexpr std::uint8_t kFrameLocalFrd = 20;              ///< MAV_FRAME_LOCAL_FRD
inline constexpr std::uint8_t kEstimatorTypeVio = 3;            ///< MAV_ESTIMATOR_TYPE_VIO
inline constexpr std::uint8_t kCompIdAutopilot = 1;             ///< MAV_COMP_ID_AUTOPILOT1
inline constexpr std::uint8_t kCompIdOnboardComputer = 191;     ///< MAV_COMP_ID_ONBOARD_COMPUTER
inline constexpr std::uint8_t kCompIdVisualInertialOdometry = 197;  ///< MAV_COMP_ID_VISUAL_INERTIAL_ODOMETRY

/// POSITION_TARGET_TYPEMASK bits: a set bit tells the vehicle to ignore that part.
namespace type_mask {
inline constexpr std::uint16_t kIgnorePosition = 1 | 2 | 4;
inline constexpr std::uint16_t kIgnoreVelocity = 8 | 16 | 32;
inline constexpr std::uint16_t kIgnoreAcceleration = 64 | 128 | 256;
inline constexpr std::uint16_t kForceSet = 512;
inline constexpr std::uint16_t kIgnoreYaw = 1024;
inline constexpr std::uint16_t kIgnoreYawRate = 2048;
}  // namespace type_mask

/// HEARTBEAT (0): who a component is and in what state.
struct Heartbeat {
  static constexpr std::uint32_t kId = 0;
  std::uint8_t type = 0;
  std::uint8_t autopilot = 0;
  std::uint8_t base_mode = 0;
  std::uint32_t custom_mode = 0;
  std::uint8_t system_status = 0;
  std::uint8_t mavlink_version = 3;

  template <typename Self, typename Visitor>
  static void visitFields(Self& m, Visitor&& v) {
    v("type", m.type), v("autopilot", m.autopilot), v("base_mode", m.base_mode), v("custom_mode", m.custom_mode),
        v("system_status", m.system_status), v("mavlink_version", m.mavlink_version);
  }
};

/// SYS_STATUS (1): sensors, load and battery.
struct SysStatus {
  static constexpr std::uint32_t kId = 1;
  std::uint32_t onboard_control_sensors_present = 0;
  std::uint32_t onboard_control_sensors_enabled = 0;
  std::uint32_t onboard_control_sensors_health = 0;
  std::uint16_t load = 0;             ///< d%
  std::uint16_t voltage_battery = 0;  ///< mV, UINT16_MAX unknown
  std::int16_t current_battery = 0;   ///< cA, -1 unknown
  std::int8_t battery_remaining = 0;  ///< %, -1 unknown
  std::uint16_t drop_rate_comm = 0;
  std::uint16_t errors_comm = 0;
  std::uint16_t errors_count1 = 0;
  std::uint16_t errors_count2 = 0;
  std::uint16_t errors_count3 = 0;
  std::uint16_t errors_count4 = 0;
  std::uint32_t onboard_control_sensors_present_extended = 0;
  std::uint32_t onboard_control_sensors_enabled_extended = 0;
  std::uint32_t onboard_control_sensors_health_extended = 0;

  template <typename Self, typename Visitor>
  static void visitFields(Self& m, Visitor&& v) {
    v("onboard_control_sensors_present", m.onboard_control_sensors_present),
        v("onboard_control_sensors_enabled", m.onboard_control_sensors_enabled),
        v("onboard_control_sensors_health", m.onboard_control_sensors_health), v("load", m.load),
        v("voltage_battery", m.voltage_battery), v("current_battery", m.current_battery),
        v("battery_remaining", m.battery_remaining), v("drop_rate_comm", m.drop_rate_comm), v("errors_comm", m.errors_comm),
        v("errors_count1", m.errors_count1), v("errors_count2", m.errors_count2), v("errors_count3", m.errors_count3),
        v("errors_count4", m.errors_count4),
        v("onboard_control_sensors_present_extended", m.onboard_control_sensors_present_extended),
        v("onboard_control_sensors_enabled_extended", m.onboard_control_sensors_enabled_extended),
        v("onboard_control_sensors_health_extended", m.onboard_control_sensors_health_extended);
  }
};

/// ATTITUDE_QUATERNION (31): q_ned_frd (w, x, y, z) and the FRD body rates, rad/s.
struct AttitudeQuaternion {
  static constexpr std::uint32_t kId = 31;
  std::uint32_t time_boot_ms = 0;
  float q1 = 1.0f, q2 = 0.0f, q3 = 0.0f, q4 = 0.0f;
  float rollspeed = 0.0f, pitchspeed = 0.0f, yawspeed = 0.0f;
  std::array<float, 4> repr_offset_q{};

  template <typename Self, typename Visitor>
  static void visitFields(Self& m, Visitor&& v) {
    v("time_boot_ms", m.time_boot_ms), v("q1", m.q1), v("q2", m.q2), v("q3", m.q3), v("q4", m.q4),
        v("rollspeed", m.rollspeed), v("pitchspeed", m.pitchspeed), v("yawspeed", m.yawspeed),
        v("repr_offset_q", m.repr_offset_q);
  }
};

/// LOCAL_POSITION_NED (32): position (m) and velocity (m/s) in the local NED frame.
struct LocalPositionNed {
  static constexpr std::uint32_t kId = 32;
  std::uint32_t time_boot_ms = 0;
  float x = 0.0f, y = 0.0f, z = 0.0f;
  float vx = 0.0f, vy = 0.0f, vz = 0.0f;

  template <typename Self, typename Visitor>
  static void visitFields(Self& m, Visitor&& v) {
    v("time_boot_ms", m.time_boot_ms), v("x", m.x), v("y", m.y), v("z", m.z), v("vx", m.vx), v("vy", m.vy), v("vz", m.vz);
  }
};

/// COMMAND_LONG (76): a command with seven parameters.
struct CommandLong {
  static constexpr std::uint32_t kId = 76;
  std::uint8_t target_system = 0;
  std::uint8_t target_component = 0;
  std::uint16_t command = 0;
  std::uint8_t confirmation = 0;  ///< 0 first, +1 per retransmission
  float param1 = 0.0f, param2 = 0.0f, param3 = 0.0f, param4 = 0.0f, param5 = 0.0f, param6 = 0.0f, param7 = 0.0f;

  template <typename Self, typename Visitor>
  static void visitFields(Self& m, Visitor&& v) {
    v("target_system", m.target_system), v("target_component", m.target_component), v("command", m.command),
        v("confirmation", m.confirmation), v("param1", m.param1), v("param2", m.param2), v("param3", m.param3),
        v("param4", m.param4), v("param5", m.param5), v("param6", m.param6), v("param7", m.param7);
  }
};

/// COMMAND_ACK (77): the answer to a command.
struct CommandAck {
  static constexpr std::uint32_t kId = 77;
  std::uint16_t command = 0;
  std::uint8_t result = 0;  ///< MAV_RESULT
  std::uint8_t progress = 0;
  std::int32_t result_param2 = 0;
  std::uint8_t target_system = 0;
  std::uint8_t target_component = 0;

  template <typename Self, typename Visitor>
  static void visitFields(Self& m, Visitor&& v) {
    v("command", m.command), v("result", m.result), v("progress", m.progress), v("result_param2", m.result_param2),
        v("target_system", m.target_system), v("target_component", m.target_component);
  }
};

/// The position, velocity, acceleration and yaw target of SET_POSITION_TARGET_LOCAL_NED
/// and POSITION_TARGET_LOCAL_NED (NED, m, m/s, m/s², rad, rad/s).
struct PositionTarget {
  std::uint32_t time_boot_ms = 0;
  std::uint8_t coordinate_frame = kFrameLocalNed;
  std::uint16_t type_mask = 0;
  float x = 0.0f, y = 0.0f, z = 0.0f;
  float vx = 0.0f, vy = 0.0f, vz = 0.0f;
  float afx = 0.0f, afy = 0.0f, afz = 0.0f;
  float yaw = 0.0f, yaw_rate = 0.0f;

  template <typename Self, typename Visitor>
  static void visitTarget(Self& m, Visitor&& v) {
    v("time_boot_ms", m.time_boot_ms), v("coordinate_frame", m.coordinate_frame), v("type_mask", m.type_mask), v("x", m.x),
        v("y", m.y), v("z", m.z), v("vx", m.vx), v("vy", m.vy), v("vz", m.vz), v("afx", m.afx), v("afy", m.afy),
        v("afz", m.afz), v("yaw", m.yaw), v("yaw_rate", m.yaw_rate);
  }
};

/// SET_POSITION_TARGET_LOCAL_NED (84): the offboard setpoint the companion streams.
struct SetPositionTargetLocalNed : PositionTarget {
  static constexpr std::uint32_t kId = 84;
  std::uint8_t target_system = 0;
  std::uint8_t target_component = 0;

  template <typename Self, typename Visitor>
  static void visitFields(Self& m, Visitor&& v) {
    visitTarget(m, v);
    v("target_system", m.target_system), v("target_component", m.target_component);
  }
};

/// POSITION_TARGET_LOCAL_NED (85): the setpoint the vehicle is following.
struct PositionTargetLocalNed : PositionTarget {
  static constexpr std::uint32_t kId = 85;

  template <typename Self, typename Visitor>
  static void visitFields(Self& m, Visitor&& v) {
    visitTarget(m, v);
  }
};

/// HIGHRES_IMU (105): the IMU in FRD (m/s², rad/s; magnetometer in gauss, pressures in hPa).
struct HighresImu {
  static constexpr std::uint32_t kId = 105;
  std::uint64_t time_usec = 0;
  float xacc = 0.0f, yacc = 0.0f, zacc = 0.0f;
  float xgyro = 0.0f, ygyro = 0.0f, zgyro = 0.0f;
  float xmag = 0.0f, ymag = 0.0f, zmag = 0.0f;
  float abs_pressure = 0.0f, diff_pressure = 0.0f, pressure_alt = 0.0f, temperature = 0.0f;
  std::uint16_t fields_updated = 0;  ///< HIGHRES_IMU_UPDATED_FLAGS
  std::uint8_t id = 0;

  template <typename Self, typename Visitor>
  static void visitFields(Self& m, Visitor&& v) {
    v("time_usec", m.time_usec), v("xacc", m.xacc), v("yacc", m.yacc), v("zacc", m.zacc), v("xgyro", m.xgyro),
        v("ygyro", m.ygyro), v("zgyro", m.zgyro), v("xmag", m.xmag), v("ymag", m.ymag), v("zmag", m.zmag),
        v("abs_pressure", m.abs_pressure), v("diff_pressure", m.diff_pressure), v("pressure_alt", m.pressure_alt),
        v("temperature", m.temperature), v("fields_updated", m.fields_updated), v("id", m.id);
  }
};

/// TIMESYNC (111): tc1 = 0 asks; the answer echoes ts1 with tc1 its own time (ns).
struct Timesync {
  static constexpr std::uint32_t kId = 111;
  std::int64_t tc1 = 0;
  std::int64_t ts1 = 0;
  std::uint8_t target_system = 0;
  std::uint8_t target_component = 0;

  template <typename Self, typename Visitor>
  static void visitFields(Self& m, Visitor&& v) {
    v("tc1", m.tc1), v("ts1", m.ts1), v("target_system", m.target_system), v("target_component", m.target_component);
  }
};

/// One mG (HIL_STATE_QUATERNION's unit of acceleration), in m/s².
inline constexpr double kMilliG_m_s2 = 9.80665e-3;

/// HIL_STATE_QUATERNION (115): a simulator's truth (q_ned_frd, FRD rates, lat/lon in
/// 1e-7 deg, alt in mm, velocities in cm/s, accelerations in mG).
struct HilStateQuaternion {
  static constexpr std::uint32_t kId = 115;
  std::uint64_t time_usec = 0;
  std::array<float, 4> attitude_quaternion{1.0f, 0.0f, 0.0f, 0.0f};
  float rollspeed = 0.0f, pitchspeed = 0.0f, yawspeed = 0.0f;
  std::int32_t lat = 0, lon = 0, alt = 0;
  std::int16_t vx = 0, vy = 0, vz = 0;
  std::uint16_t ind_airspeed = 0, true_airspeed = 0;
  std::int16_t xacc = 0, yacc = 0, zacc = 0;

  template <typename Self, typename Visitor>
  static void visitFields(Self& m, Visitor&& v) {
    v("time_usec", m.time_usec), v("attitude_quaternion", m.attitude_quaternion), v("rollspeed", m.rollspeed),
        v("pitchspeed", m.pitchspeed), v("yawspeed", m.yawspeed), v("lat", m.lat), v("lon", m.lon), v("alt", m.alt),
        v("vx", m.vx), v("vy", m.vy), v("vz", m.vz), v("ind_airspeed", m.ind_airspeed), v("true_airspeed", m.true_airspeed),
        v("xacc", m.xacc), v("yacc", m.yacc), v("zacc", m.zacc);
  }
};

/// STATUSTEXT (253): a text of up to 50 characters (not NUL-terminated when full).
struct StatusText {
  static constexpr std::uint32_t kId = 253;
  std::uint8_t severity = 6;  ///< MAV_SEVERITY_INFO
  std::array<char, 50> text{};
  std::uint16_t id = 0;
  std::uint8_t chunk_seq = 0;

  template <typename Self, typename Visitor>
  static void visitFields(Self& m, Visitor&& v) {
    v("severity", m.severity), v("text", m.text), v("id", m.id), v("chunk_seq", m.chunk_seq);
  }
};

/// ODOMETRY (331): a pose and twist estimate (external vision for PX4's EKF2).
struct Odometry {
  static constexpr std::uint32_t kId = 331;
  std::uint64_t time_usec = 0;
  std::uint8_t frame_id = kFrameLocalFrd;
  std::uint8_t child_frame_id = kFrameBodyFrd;
  float x = 0.0f, y = 0.0f, z = 0.0f;
  std::array<float, 4> q{1.0f, 0.0f, 0.0f, 0.0f};
  float vx = 0.0f, vy = 0.0f, vz = 0.0f;
  float rollspeed = 0.0f, pitchspeed = 0.0f, yawspeed = 0.0f;
  std::array<float, 21> pose_covariance{};   ///< upper triangle, row-major; NaN in [0]: unknown
  std::array<float, 21> velocity_covariance{};
  std::uint8_t reset_counter = 0;
  std::uint8_t estimator_type = 0;
  std::int8_t quality = 0;  ///< %, 0 unknown, -1 invalid

  template <typename Self, typename Visitor>
  static void visitFields(Self& m, Visitor&& v) {
    v("time_usec", m.time_usec), v("frame_id", m.frame_id), v("child_frame_id", m.child_frame_id), v("x", m.x), v("y", m.y),
        v("z", m.z), v("q", m.q), v("vx", m.vx), v("vy", m.vy), v("vz", m.vz), v("rollspeed", m.rollspeed),
        v("pitchspeed", m.pitchspeed), v("yawspeed", m.yawspeed), v("pose_covariance", m.pose_covariance),
        v("velocity_covariance", m.velocity_covariance), v("reset_counter", m.reset_counter),
        v("estimator_type", m.estimator_type), v("quality", m.quality);
  }
};

}  // namespace quadtrack::mavlink
