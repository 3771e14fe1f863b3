#pragma once
// The MAVLink messages quadtrack speaks, as common.xml defines them, and their layouts.

#include <cstdint>
#include <vector>

#include "mavlink/message_layout.hpp"

namespace quadtrack::mavlink {

/// The definitions of HEARTBEAT (0, minimal.xml), SYS_STATUS (1), ATTITUDE_QUATERNION (31),
/// LOCAL_POSITION_NED (32), COMMAND_LONG (76), COMMAND_ACK (77),
/// SET_POSITION_TARGET_LOCAL_NED (84), POSITION_TARGET_LOCAL_NED (85), HIGHRES_IMU (105),
/// TIMESYNC (111), HIL_STATE_QUATERNION (115), STATUSTEXT (253) and ODOMETRY (331), with
/// their fields in the XML's order (message_definitions/v1.0/common.xml and minimal.xml of
/// https://github.com/mavlink/mavlink).
std::vector<MessageDefinition> quadtrackMessageDefinitions();

/// Layouts by message id.
class MessageCatalog {
 public:
  /// quadtrack's messages (quadtrackMessageDefinitions).
  MessageCatalog();
  explicit MessageCatalog(const std::vector<MessageDefinition>& definitions);

  /// The layout of a message id, or nullptr when the catalog does not hold it.
  const MessageLayout* find(std::uint32_t id) const;
  const std::vector<MessageLayout>& layouts() const { return layouts_; }

 private:
  std::vector<MessageLayout> layouts_;  // by ascending id
};

}  // namespace quadtrack::mavlink
