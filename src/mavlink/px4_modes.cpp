#include "mavlink/px4_modes.hpp"

namespace quadtrack::mavlink {

std::string px4ModeName(std::uint32_t custom_mode) {
  const std::uint8_t sub = px4SubModeOf(custom_mode);
  switch (static_cast<Px4MainMode>(px4MainModeOf(custom_mode))) {
    case Px4MainMode::kManual: return "MANUAL";
    case Px4MainMode::kAltitude: return "ALTCTL";
    case Px4MainMode::kPosition: return "POSCTL";
    case Px4MainMode::kAcro: return "ACRO";
    case Px4MainMode::kOffboard: return "OFFBOARD";
    case Px4MainMode::kStabilized: return "STABILIZED";
    case Px4MainMode::kAuto: {
      const char* names[] = {"AUTO", "AUTO.READY", "AUTO.TAKEOFF", "AUTO.LOITER", "AUTO.MISSION", "AUTO.RTL", "AUTO.LAND"};
      return sub <= 6 ? names[sub] : "AUTO." + std::to_string(sub);
    }
  }
  return "mode " + std::to_string(custom_mode);
}

}  // namespace quadtrack::mavlink
