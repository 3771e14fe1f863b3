#include "mavlink/offboard_state_machine.hpp"

#include <cmath>

#include <fmt/format.h>

#include "common/validation.hpp"

namespace quadtrack::mavlink {
namespace {

constexpr std::uint32_t kOffboard = px4CustomMode(Px4MainMode::kOffboard);
constexpr std::uint32_t kHold = px4CustomMode(Px4MainMode::kAuto, Px4AutoMode::kLoiter);
constexpr std::uint32_t kLand = px4CustomMode(Px4MainMode::kAuto, Px4AutoMode::kLand);
constexpr float kForceDisarm = 21196.0f;  // MAV_CMD_COMPONENT_ARM_DISARM param2: disarm in flight

}  // namespace

bool OffboardStateMachineOptions::isValid(std::string* error) const {
  if (!(setpoint_timeout_s > 0.0)) return common::reportInvalid(error, "setpoint_timeout_s must be > 0");
  if (!(min_stream_rate_hz > 0.0)) return common::reportInvalid(error, "min_stream_rate_hz must be > 0");
  if (!(stream_window_s * min_stream_rate_hz >= 1.0)) {
    return common::reportInvalid(error, "stream_window_s must hold at least one setpoint at min_stream_rate_hz");
  }
  if (!(land_speed_m_s > 0.0)) return common::reportInvalid(error, "land_speed_m_s must be > 0");
  return true;
}

OffboardStateMachine::OffboardStateMachine(OffboardStateMachineOptions options, std::uint8_t system_id,
                                           std::uint8_t component_id)
    : options_(options), system_id_(system_id), component_id_(component_id) {}

void OffboardStateMachine::startAirborne(const VehicleState& state) {
  armed_ = true;
  hold(state);
}

CommandAck OffboardStateMachine::answer(const CommandLong& command, std::uint8_t result) const {
  CommandAck ack;
  ack.command = command.command;
  ack.result = result;
  return ack;
}

bool OffboardStateMachine::streaming(double t) const {
  if (!setpoint_ || setpoint_times_.empty() || t - setpoint_times_.back() > options_.setpoint_timeout_s) return false;
  std::size_t recent = 0;
  for (const double time : setpoint_times_) recent += t - time <= options_.stream_window_s ? 1 : 0;
  return static_cast<double>(recent) >= options_.min_stream_rate_hz * options_.stream_window_s;
}

void OffboardStateMachine::hold(const VehicleState& state) {
  custom_mode_ = kHold;
  hold_ = {};
  hold_.kind = VehicleTarget::Kind::kHold;
  hold_.p_ned = state.p_ned;
  hold_.yaw_ned = state.yaw_ned;
}

std::uint8_t OffboardStateMachine::arm(const CommandLong& command, const VehicleState& state) {
  if (command.param1 == 1.0f) {
    if (armed_) return kResultAccepted;
    if (!state.landed) return kResultDenied;
    if (custom_mode_ == kOffboard && !setpoint_) return kResultDenied;
    armed_ = true;
    if (custom_mode_ != kOffboard) hold(state);
    return kResultAccepted;
  }
  if (command.param1 != 0.0f) return kResultDenied;
  if (!armed_) return kResultAccepted;
  if (!state.landed && command.param2 != kForceDisarm) return kResultDenied;
  armed_ = false;
  return kResultAccepted;
}

std::uint8_t OffboardStateMachine::setMode(const CommandLong& command, double t, const VehicleState& state) {
  // The parameters are floats off the wire: only whole numbers in a byte's range are modes
  // (casting anything else is undefined).
  auto byteOf = [](float value) -> std::optional<std::uint8_t> {
    if (!(value >= 0.0f && value <= 255.0f) || value != std::floor(value)) return std::nullopt;
    return static_cast<std::uint8_t>(value);
  };
  const std::optional<std::uint8_t> base = byteOf(command.param1);
  const std::optional<std::uint8_t> main_mode = byteOf(command.param2);
  const std::optional<std::uint8_t> sub_mode = byteOf(command.param3);
  if (!base || !main_mode || !sub_mode || (*base & kModeFlagCustomModeEnabled) == 0) return kResultUnsupported;
  const auto main = static_cast<Px4MainMode>(*main_mode);
  const auto sub = static_cast<Px4AutoMode>(*sub_mode);
  if (main == Px4MainMode::kOffboard) {
    if (!streaming(t)) return kResultTemporarilyRejected;
    custom_mode_ = kOffboard;
    return kResultAccepted;
  }
  if (main == Px4MainMode::kPosition || (main == Px4MainMode::kAuto && sub == Px4AutoMode::kLoiter)) {
    hold(state);
    return kResultAccepted;
  }
  if (main == Px4MainMode::kAuto && sub == Px4AutoMode::kLand) {
    if (!armed_) return kResultDenied;
    hold(state);
    custom_mode_ = kLand;
    hold_.kind = VehicleTarget::Kind::kLand;
    return kResultAccepted;
  }
  return kResultUnsupported;
}

std::optional<CommandAck> OffboardStateMachine::handleCommand(const CommandLong& command, double t, const VehicleState& state) {
  const bool for_us = (command.target_system == system_id_ || command.target_system == 0) &&
                      (command.target_component == component_id_ || command.target_component == 0);
  if (!for_us) return std::nullopt;
  switch (command.command) {
    case kCmdComponentArmDisarm: return answer(command, arm(command, state));
    case kCmdDoSetMode: return answer(command, setMode(command, t, state));
    case kCmdNavLand: {
      CommandLong land = command;
      land.param1 = kModeFlagCustomModeEnabled;
      land.param2 = static_cast<float>(Px4MainMode::kAuto);
      land.param3 = static_cast<float>(Px4AutoMode::kLand);
      return answer(command, setMode(land, t, state));
    }
    default: return answer(command, kResultUnsupported);
  }
}

void OffboardStateMachine::handleSetpoint(const SetPositionTargetLocalNed& setpoint, double t) {
  const bool for_us = (setpoint.target_system == system_id_ || setpoint.target_system == 0) &&
                      (setpoint.target_component == component_id_ || setpoint.target_component == 0);
  // Position all or nothing, and then the velocity all: a mask that drops some axes is not
  // followed (rather than followed wrongly on all of them).
  auto all = [&](std::uint16_t bits) { return (setpoint.type_mask & bits) == bits; };
  auto none = [&](std::uint16_t bits) { return (setpoint.type_mask & bits) == 0; };
  const bool usable = none(type_mask::kIgnorePosition) || (all(type_mask::kIgnorePosition) && none(type_mask::kIgnoreVelocity));
  if (!for_us || setpoint.coordinate_frame != kFrameLocalNed || !usable) return;
  setpoint_ = setpoint;
  setpoint_times_.push_back(t);
  while (!setpoint_times_.empty() && t - setpoint_times_.front() > options_.stream_window_s) setpoint_times_.pop_front();
}

std::vector<std::string> OffboardStateMachine::update(double t, const VehicleState& state) {
  std::vector<std::string> events;
  const bool lost = !setpoint_ || setpoint_times_.empty() || t - setpoint_times_.back() > options_.setpoint_timeout_s;
  if (custom_mode_ == kOffboard && lost) {
    hold(state);
    events.push_back(fmt::format("offboard lost: no setpoint for {:.2f} s, holding at ({:.2f}, {:.2f}, {:.2f}) NED",
                                 options_.setpoint_timeout_s, state.p_ned.x(), state.p_ned.y(), state.p_ned.z()));
  }
  if (custom_mode_ == kLand && armed_ && state.landed) {
    armed_ = false;
    events.emplace_back("landed: disarmed");
  }
  return events;
}

VehicleTarget OffboardStateMachine::target() const {
  if (!armed_) return {};
  if (custom_mode_ != kOffboard || !setpoint_) {
    VehicleTarget held = hold_;
    if (held.kind == VehicleTarget::Kind::kLand) held.v_ned = Eigen::Vector3d(0.0, 0.0, options_.land_speed_m_s);
    return held;
  }
  const SetPositionTargetLocalNed& s = *setpoint_;
  VehicleTarget target;
  target.kind = VehicleTarget::Kind::kOffboard;
  auto uses = [&](std::uint16_t bits) { return (s.type_mask & bits) == 0; };
  target.use_position = uses(type_mask::kIgnorePosition);
  if (target.use_position) target.p_ned = Eigen::Vector3d(s.x, s.y, s.z);
  if (uses(type_mask::kIgnoreVelocity)) target.v_ned = Eigen::Vector3d(s.vx, s.vy, s.vz);
  if (uses(type_mask::kIgnoreAcceleration)) target.a_ned = Eigen::Vector3d(s.afx, s.afy, s.afz);
  target.yaw_ned = uses(type_mask::kIgnoreYaw) ? s.yaw : hold_.yaw_ned;
  if (uses(type_mask::kIgnoreYawRate)) target.yaw_rate_ned = s.yaw_rate;
  return target;
}

Heartbeat OffboardStateMachine::heartbeat() const {
  Heartbeat heartbeat;
  heartbeat.type = kMavTypeQuadrotor;
  heartbeat.autopilot = kMavAutopilotPx4;
  heartbeat.base_mode = static_cast<std::uint8_t>(kModeFlagCustomModeEnabled | (armed_ ? kModeFlagSafetyArmed : 0));
  heartbeat.custom_mode = custom_mode_;
  heartbeat.system_status = armed_ ? kMavStateActive : kMavStateStandby;
  return heartbeat;
}

}  // namespace quadtrack::mavlink
