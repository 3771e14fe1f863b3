#include "mavlink/message_catalog.hpp"

#include <algorithm>

namespace quadtrack::mavlink {

// The fields as common.xml declares them (type, name, array length, extension); the
// payload order and CRC_EXTRA follow from message_layout.hpp.
std::vector<MessageDefinition> quadtrackMessageDefinitions() {
  constexpr bool kExt = true;
  return {
      {0, "HEARTBEAT",
       {{"uint8_t", "type"}, {"uint8_t", "autopilot"}, {"uint8_t", "base_mode"}, {"uint32_t", "custom_mode"},
        {"uint8_t", "system_status"}, {"uint8_t", "mavlink_version"}}},  // uint8_t_mavlink_version on the wire is uint8_t
      {1, "SYS_STATUS",
       {{"uint32_t", "onboard_control_sensors_present"}, {"uint32_t", "onboard_control_sensors_enabled"},
        {"uint32_t", "onboard_control_sensors_health"}, {"uint16_t", "load"}, {"uint16_t", "voltage_battery"},
        {"int16_t", "current_battery"}, {"int8_t", "battery_remaining"}, {"uint16_t", "drop_rate_comm"},
        {"uint16_t", "errors_comm"}, {"uint16_t", "errors_count1"}, {"uint16_t", "errors_count2"},
        {"uint16_t", "errors_count3"}, {"uint16_t", "errors_count4"},
        {"uint32_t", "onboard_control_sensors_present_extended", 0, kExt},
        {"uint32_t", "onboard_control_sensors_enabled_extended", 0, kExt},
        {"uint32_t", "onboard_control_sensors_health_extended", 0, kExt}}},
      {31, "ATTITUDE_QUATERNION",
       {{"uint32_t", "time_boot_ms"}, {"float", "q1"}, {"float", "q2"}, {"float", "q3"}, {"float", "q4"},
        {"float", "rollspeed"}, {"float", "pitchspeed"}, {"float", "yawspeed"}, {"float", "repr_offset_q", 4, kExt}}},
      {32, "LOCAL_POSITION_NED",
       {{"uint32_t", "time_boot_ms"}, {"float", "x"}, {"float", "y"}, {"float", "z"}, {"float", "vx"}, {"float", "vy"},
        {"float", "vz"}}},
      {76, "COMMAND_LONG",
       {{"uint8_t", "target_system"}, {"uint8_t", "target_component"}, {"uint16_t", "command"}, {"uint8_t", "confirmation"},
        {"float", "param1"}, {"float", "param2"}, {"float", "param3"}, {"float", "param4"}, {"float", "param5"},
        {"float", "param6"}, {"float", "param7"}}},
      {77, "COMMAND_ACK",
       {{"uint16_t", "command"}, {"uint8_t", "result"}, {"uint8_t", "progress", 0, kExt}, {"int32_t", "result_param2", 0, kExt},
        {"uint8_t", "target_system", 0, kExt}, {"uint8_t", "target_component", 0, kExt}}},
      {84, "SET_POSITION_TARGET_LOCAL_NED",
       {{"uint32_t", "time_boot_ms"}, {"uint8_t", "target_system"}, {"uint8_t", "target_component"},
        {"uint8_t", "coordinate_frame"}, {"uint16_t", "type_mask"}, {"float", "x"}, {"float", "y"}, {"float", "z"},
        {"float", "vx"}, {"float", "vy"}, {"float", "vz"}, {"float", "afx"}, {"float", "afy"}, {"float", "afz"},
        {"float", "yaw"}, {"float", "yaw_rate"}}},
      {85, "POSITION_TARGET_LOCAL_NED",
       {{"uint32_t", "time_boot_ms"}, {"uint8_t", "coordinate_frame"}, {"uint16_t", "type_mask"}, {"float", "x"},
        {"float", "y"}, {"float", "z"}, {"float", "vx"}, {"float", "vy"}, {"float", "vz"}, {"float", "afx"},
        {"float", "afy"}, {"float", "afz"}, {"float", "yaw"}, {"float", "yaw_rate"}}},
      {105, "HIGHRES_IMU",
       {{"uint64_t", "time_usec"}, {"float", "xacc"}, {"float", "yacc"}, {"float", "zacc"}, {"float", "xgyro"},
        {"float", "ygyro"}, {"float", "zgyro"}, {"float", "xmag"}, {"float", "ymag"}, {"float", "zmag"},
        {"float", "abs_pressure"}, {"float", "diff_pressure"}, {"float", "pressure_alt"}, {"float", "temperature"},
        {"uint16_t", "fields_updated"}, {"uint8_t", "id", 0, kExt}}},
      {111, "TIMESYNC",
       {{"int64_t", "tc1"}, {"int64_t", "ts1"}, {"uint8_t", "target_system", 0, kExt},
        {"uint8_t", "target_component", 0, kExt}}},
      {115, "HIL_STATE_QUATERNION",
       {{"uint64_t", "time_usec"}, {"float", "attitude_quaternion", 4}, {"float", "rollspeed"}, {"float", "pitchspeed"},
        {"float", "yawspeed"}, {"int32_t", "lat"}, {"int32_t", "lon"}, {"int32_t", "alt"}, {"int16_t", "vx"},
        {"int16_t", "vy"}, {"int16_t", "vz"}, {"uint16_t", "ind_airspeed"}, {"uint16_t", "true_airspeed"},
        {"int16_t", "xacc"}, {"int16_t", "yacc"}, {"int16_t", "zacc"}}},
      {253, "STATUSTEXT",
       {{"uint8_t", "severity"}, {"char", "text", 50}, {"uint16_t", "id", 0, kExt}, {"uint8_t", "chunk_seq", 0, kExt}}},
      {331, "ODOMETRY",
       {{"uint64_t", "time_usec"}, {"uint8_t", "frame_id"}, {"uint8_t", "child_frame_id"}, {"float", "x"}, {"float", "y"},
        {"float", "z"}, {"float", "q", 4}, {"float", "vx"}, {"float", "vy"}, {"float", "vz"}, {"float", "rollspeed"},
        {"float", "pitchspeed"}, {"float", "yawspeed"}, {"float", "pose_covariance", 21}, {"float", "velocity_covariance", 21},
        {"uint8_t", "reset_counter", 0, kExt}, {"uint8_t", "estimator_type", 0, kExt}, {"int8_t", "quality", 0, kExt}}},
  };
}

MessageCatalog::MessageCatalog() : MessageCatalog(quadtrackMessageDefinitions()) {}

MessageCatalog::MessageCatalog(const std::vector<MessageDefinition>& definitions) {
  for (const MessageDefinition& definition : definitions) layouts_.push_back(layoutOf(definition));
  std::sort(layouts_.begin(), layouts_.end(), [](const MessageLayout& a, const MessageLayout& b) { return a.id < b.id; });
}

const MessageLayout* MessageCatalog::find(std::uint32_t id) const {
  const auto it = std::lower_bound(layouts_.begin(), layouts_.end(), id, [](const MessageLayout& l, std::uint32_t v) { return l.id < v; });
  return it != layouts_.end() && it->id == id ? &*it : nullptr;
}

}  // namespace quadtrack::mavlink
