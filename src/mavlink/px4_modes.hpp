#pragma once
// PX4's flight modes as HEARTBEAT.custom_mode and MAV_CMD_DO_SET_MODE carry them: the
// main mode in bits 16-23 and the sub mode in bits 24-31 (PX4's px4_custom_mode.h).

#include <cstdint>
#include <string>

namespace quadtrack::mavlink {

/// PX4's main modes (PX4_CUSTOM_MAIN_MODE_*).
enum class Px4MainMode : std::uint8_t {
  kManual = 1,
  kAltitude = 2,
  kPosition = 3,
  kAuto = 4,
  kAcro = 5,
  kOffboard = 6,
  kStabilized = 7,
};

/// PX4's sub modes of AUTO (PX4_CUSTOM_SUB_MODE_AUTO_*).
enum class Px4AutoMode : std::uint8_t {
  kNone = 0,
  kReady = 1,
  kTakeoff = 2,
  kLoiter = 3,  ///< "Hold"
  kMission = 4,
  kRtl = 5,
  kLand = 6,
};

/// custom_mode for a main and sub mode.
constexpr std::uint32_t px4CustomMode(Px4MainMode main, Px4AutoMode sub = Px4AutoMode::kNone) {
  return (static_cast<std::uint32_t>(main) << 16) | (static_cast<std::uint32_t>(sub) << 24);
}
constexpr std::uint8_t px4MainModeOf(std::uint32_t custom_mode) { return static_cast<std::uint8_t>((custom_mode >> 16) & 0xFF); }
constexpr std::uint8_t px4SubModeOf(std::uint32_t custom_mode) { return static_cast<std::uint8_t>((custom_mode >> 24) & 0xFF); }

/// "OFFBOARD", "AUTO.LOITER", ... of a custom_mode, as QGroundControl names them.
std::string px4ModeName(std::uint32_t custom_mode);

}  // namespace quadtrack::mavlink
