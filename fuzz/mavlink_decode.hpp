#pragma once
// Every message quadtrack decodes, tried on a received frame (codec.hpp has no decode-any
// entry point: a receiver asks for the messages it wants), and a HEARTBEAT's mode named as
// the companion logs it.
#include <string>

#include "mavlink/codec.hpp"
#include "mavlink/messages.hpp"
#include "mavlink/px4_modes.hpp"

namespace quadtrack::fuzz {

template <typename... Messages>
std::size_t decodeAs(const mavlink::Frame& frame, const mavlink::MessageCatalog& catalog) {
  return (static_cast<std::size_t>(mavlink::decodeMessage<Messages>(frame, catalog).has_value()) + ...);
}

/// How many of the messages the frame decoded as (0 or 1).
inline std::size_t decodeFrame(const mavlink::Frame& frame, const mavlink::MessageCatalog& catalog) {
  namespace mav = mavlink;
  if (const auto heartbeat = mav::decodeMessage<mav::Heartbeat>(frame, catalog)) {
    (void)mav::px4ModeName(heartbeat->custom_mode);
  }
  return decodeAs<mav::Heartbeat, mav::SysStatus, mav::AttitudeQuaternion, mav::LocalPositionNed, mav::CommandLong,
                  mav::CommandAck, mav::SetPositionTargetLocalNed, mav::PositionTargetLocalNed, mav::HighresImu,
                  mav::Timesync, mav::HilStateQuaternion, mav::StatusText, mav::Odometry>(frame, catalog);
}

}  // namespace quadtrack::fuzz
