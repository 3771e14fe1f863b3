#pragma once
// The companion's end of the offboard link for a program that keeps its own pace (a ROS
// node): nothing here waits. The caller calls update() often (faster than the setpoint
// rate, e.g. from a thread of its own) with its monotonic clock; update() reads what arrived, sends the heartbeat (1 Hz), streams the
// latest setpoint (at the setpoint rate) and walks PX4's handshake: a second of live
// setpoints first (PX4 refuses OFFBOARD without a stream), then DO_SET_MODE OFFBOARD until
// the vehicle is in it, each retried every retry_s, and only with options.arm (off by
// default: a pilot arms) ARM until it is armed. Once the vehicle has been in OFFBOARD, or
// armed, the companion never asks for either again: a mode a pilot, a ground station or a
// failsafe chose afterwards stands, and so does a disarm (phase kLeftOffboard). A setpoint
// the caller stopped renewing (no estimate) is not streamed: PX4 then holds by itself
// (COM_OF_LOSS_T). hold() asks the vehicle to hold (AUTO.LOITER), for the companion's exit.
// Clocks: now_s is the caller's monotonic clock; the time fields of the messages
// (time_boot_ms, time_usec) are the caller's too, and TIMESYNC is not answered, so PX4
// stamps external vision on arrival (EKF2_EV_DELAY covers the latency).

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "mavlink/connection.hpp"
#include "mavlink/offboard_messages.hpp"

namespace quadtrack::mavlink {

/// Rates and ids of the companion.
struct OffboardCompanionOptions {
  double setpoint_rate_hz = 50.0;  ///< PX4 wants more than 2 Hz
  double stream_before_offboard_s = 1.0;  ///< live stream before the first OFFBOARD request
  double retry_s = 0.5;            ///< between requests of a mode or arming
  double max_setpoint_age_s = 0.2;  ///< a setpoint not renewed for this long is not streamed
  std::uint8_t vehicle_system = 1;  ///< the autopilot's system id
  bool arm = false;                ///< arm once in OFFBOARD, if disarmed (false: a pilot arms)

  /// False, with a message naming the option, for a rate or time that is not positive.
  bool isValid(std::string* error) const;
};

/// Where the handshake is.
enum class OffboardPhase {
  kNoVehicle,       ///< no heartbeat of the autopilot yet
  kStreaming,       ///< setpoints stream, before the request (or without a setpoint yet)
  kRequesting,      ///< DO_SET_MODE OFFBOARD sent, not yet in it
  kArming,          ///< in OFFBOARD, ARM sent (options.arm), not yet armed
  kOffboard,        ///< in OFFBOARD (and armed, when options.arm)
  kLeftOffboard,    ///< the vehicle left OFFBOARD, or was disarmed, after being in it: not asked again
};

/// Stable lower-case name of a phase ("no_vehicle", "streaming", ...).
const char* toString(OffboardPhase phase);

/// What the companion knows of the link.
struct OffboardCompanionStatus {
  OffboardPhase phase = OffboardPhase::kNoVehicle;
  std::optional<std::uint32_t> vehicle_mode;  ///< PX4 custom mode of the last heartbeat
  bool armed = false;
  std::uint64_t setpoints_sent = 0;
  std::uint64_t odometry_sent = 0;
  std::string last_refusal;  ///< the last command refused (MAV_RESULT), "" when none
};

/// The companion side of PX4's offboard link (see above). One thread at a time.
class OffboardCompanion {
 public:
  /// Throws std::invalid_argument for invalid options or a null link.
  OffboardCompanion(std::unique_ptr<Connection> link, OffboardCompanionOptions options = {});

  /// The setpoint to stream from now_s on; time_boot_ms is its time on the caller's clock
  /// (ms). A setpoint older than options.max_setpoint_age_s is not streamed (the caller
  /// stalled: no estimate), so that the vehicle leaves OFFBOARD for its own hold rather than
  /// fly to it.
  void setSetpoint(const EnuSetpoint& setpoint, std::uint32_t time_boot_ms, double now_s);
  /// Sends the estimate at once, as external vision (ODOMETRY) stamped time_usec (the
  /// caller's clock, µs).
  void sendOdometry(const EnuOdometry& estimate, std::uint64_t time_usec, double now_s);
  /// Reads the link and sends what is due at now_s (the caller's monotonic clock, s).
  void update(double now_s);
  /// Asks the vehicle to hold (AUTO.LOITER), repeated every retry_s until the autopilot
  /// acknowledges a request of ours or timeout_s passes (this call waits, reading `clock`,
  /// the caller's monotonic clock in s); true when accepted.
  bool hold(double now_s, double timeout_s, const std::function<double()>& clock);

  /// What the companion knows of the link now.
  const OffboardCompanionStatus& status() const { return status_; }

 private:
  // Reads the frames that arrived, waiting up to wait_s for the first.
  void receive(double now_s, double wait_s);
  void advanceHandshake(double now_s);
  bool forUs(const CommandAck& ack) const;

  std::unique_ptr<Connection> link_;
  OffboardCompanionOptions options_;
  OffboardCompanionStatus status_;
  std::optional<SetPositionTargetLocalNed> setpoint_;
  double setpoint_set_s_ = 0.0;  ///< when setpoint_ was given
  std::optional<double> stream_start_s_;
  double next_setpoint_s_ = 0.0;
  double next_heartbeat_s_ = 0.0;
  double next_request_s_ = 0.0;
  bool was_offboard_ = false;
  bool was_armed_ = false;
  std::optional<std::uint8_t> mode_ack_;  ///< the result of the last DO_SET_MODE answered
};

}  // namespace quadtrack::mavlink
