# MAVLink 2 (framing, the messages of the offboard link, NED/FRD conversions): the
# companion's and the simulated vehicle's wire. Only common: the core never sees MAVLink.
quadtrack_add_library(mavlink
  SOURCES crc.cpp message_layout.cpp message_catalog.cpp frame.cpp ned_enu.cpp udp_link.cpp link_impairment.cpp tlog.cpp px4_modes.cpp offboard_state_machine.cpp connection.cpp
          offboard_messages.cpp offboard_companion.cpp
  DEPS quadtrack::common)
