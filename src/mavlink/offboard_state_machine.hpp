#pragma once
// How the simulated vehicle behaves towards an offboard companion, after PX4's commander
// (docs.px4.io, "Offboard Mode"; parameters COM_OF_LOSS_T, COM_OBL_RC_ACT, MPC_LAND_SPEED):
//
//   state         leaves on                                   to
//   (start)       startAirborne (as after a manual take-off)  armed, HOLD where it is
//   disarmed      ARM (accepted when landed)                  armed, in its mode
//   any mode      DO_SET_MODE OFFBOARD, accepted only while   OFFBOARD
//                 setpoints stream at >= 2 Hz (else
//                 TEMPORARILY_REJECTED: PX4 refuses offboard
//                 without the stream)
//   OFFBOARD      no setpoint for setpoint_timeout_s (0.5 s)  HOLD at the position of that moment
//   any mode      DO_SET_MODE POSCTL or AUTO.LOITER           HOLD at the current position
//   armed         NAV_LAND or DO_SET_MODE AUTO.LAND           LAND: down at land_speed
//   LAND          touchdown                                   disarmed
//   armed         DISARM: accepted when landed (or forced     disarmed
//                 with 21196), DENIED in the air
//
// Commands for another system or component get no answer; commands it does not know get
// UNSUPPORTED; other modes get UNSUPPORTED. The vehicle's controller asks target() what
// to fly. Setpoints are NED (MAV_FRAME_LOCAL_NED); other frames are ignored, as is a
// setpoint whose type mask keeps only some of the position's axes, or neither position nor
// velocity.

#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "mavlink/messages.hpp"
#include "mavlink/px4_modes.hpp"

namespace quadtrack::mavlink {

/// Timeouts and rates of the state machine.
struct OffboardStateMachineOptions {
  double setpoint_timeout_s = 0.5;  ///< offboard lost after this long without a setpoint (COM_OF_LOSS_T)
  double min_stream_rate_hz = 2.0;  ///< offboard is accepted only above this setpoint rate
  double stream_window_s = 1.0;     ///< over which that rate is counted
  double land_speed_m_s = 0.7;      ///< descent of LAND (MPC_LAND_SPEED)

  /// False, with a message naming the option, when a value is out of range.
  bool isValid(std::string* error) const;
};

/// The vehicle's state the commander looks at (NED).
struct VehicleState {
  Eigen::Vector3d p_ned = Eigen::Vector3d::Zero();
  double yaw_ned = 0.0;
  bool landed = true;
};

/// What the vehicle's position controller is to follow now (NED).
struct VehicleTarget {
  enum class Kind {
    kIdle,      ///< disarmed: motors off
    kHold,      ///< hold p_ned and yaw_ned
    kOffboard,  ///< the companion's setpoint (the parts its type mask leaves)
    kLand,      ///< descend at v_ned.z() over p_ned's x, y
  };
  Kind kind = Kind::kIdle;
  Eigen::Vector3d p_ned = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_ned = Eigen::Vector3d::Zero();
  Eigen::Vector3d a_ned = Eigen::Vector3d::Zero();
  double yaw_ned = 0.0;
  double yaw_rate_ned = 0.0;
  bool use_position = true;  ///< false: follow the velocity alone (the mask ignored the position)
};

/// The commander of a PX4-like vehicle (see the table above).
class OffboardStateMachine {
 public:
  explicit OffboardStateMachine(OffboardStateMachineOptions options = {}, std::uint8_t system_id = 1,
                                std::uint8_t component_id = kCompIdAutopilot);

  /// Armed and holding at the state's position, as after a pilot's take-off: where the
  /// one-process simulation starts its flights (hovering at the scenario's start).
  void startAirborne(const VehicleState& state);
  /// A command at time t (s); the acknowledgement to send, or nullopt when it is addressed
  /// to another system or component.
  std::optional<CommandAck> handleCommand(const CommandLong& command, double t, const VehicleState& state);
  /// A setpoint received at time t.
  void handleSetpoint(const SetPositionTargetLocalNed& setpoint, double t);
  /// Advances to time t: offboard lost, touchdown. Returns what changed, as sentences.
  std::vector<std::string> update(double t, const VehicleState& state);

  VehicleTarget target() const;
  /// The HEARTBEAT a PX4 quadrotor sends in this state.
  Heartbeat heartbeat() const;
  bool armed() const { return armed_; }
  std::uint32_t customMode() const { return custom_mode_; }
  /// True when setpoints arrive fast enough for OFFBOARD at time t.
  bool streaming(double t) const;

 private:
  CommandAck answer(const CommandLong& command, std::uint8_t result) const;
  std::uint8_t arm(const CommandLong& command, const VehicleState& state);
  std::uint8_t setMode(const CommandLong& command, double t, const VehicleState& state);
  void hold(const VehicleState& state);

  OffboardStateMachineOptions options_;
  std::uint8_t system_id_;
  std::uint8_t component_id_;
  bool armed_ = false;
  std::uint32_t custom_mode_ = px4CustomMode(Px4MainMode::kPosition);
  VehicleTarget hold_;  // of HOLD and LAND
  std::optional<SetPositionTargetLocalNed> setpoint_;
  std::deque<double> setpoint_times_;  // within stream_window_s of the last
};

}  // namespace quadtrack::mavlink
