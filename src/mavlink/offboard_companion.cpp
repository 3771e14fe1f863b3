#include "mavlink/offboard_companion.hpp"

#include <stdexcept>

#include <fmt/format.h>

namespace quadtrack::mavlink {
namespace {

constexpr std::uint32_t kOffboardMode = px4CustomMode(Px4MainMode::kOffboard);

bool inOffboard(const std::optional<std::uint32_t>& mode) { return mode && px4MainModeOf(*mode) == static_cast<std::uint8_t>(Px4MainMode::kOffboard); }

}  // namespace

bool OffboardCompanionOptions::isValid(std::string* error) const {
  const auto positive = [&](double value, const char* name) {
    if (value > 0.0) return true;
    *error = fmt::format("{}: expected a positive value, got {}", name, value);
    return false;
  };
  return positive(setpoint_rate_hz, "setpoint_rate_hz") && positive(stream_before_offboard_s, "stream_before_offboard_s") &&
         positive(retry_s, "retry_s") && positive(max_setpoint_age_s, "max_setpoint_age_s");
}

const char* toString(OffboardPhase phase) {
  switch (phase) {
    case OffboardPhase::kNoVehicle: return "no_vehicle";
    case OffboardPhase::kStreaming: return "streaming";
    case OffboardPhase::kRequesting: return "requesting_offboard";
    case OffboardPhase::kArming: return "arming";
    case OffboardPhase::kOffboard: return "offboard";
    case OffboardPhase::kLeftOffboard: return "left_offboard";
  }
  return "unknown";
}

OffboardCompanion::OffboardCompanion(std::unique_ptr<Connection> link, OffboardCompanionOptions options)
    : link_(std::move(link)), options_(options) {
  std::string error;
  if (!options_.isValid(&error)) throw std::invalid_argument("OffboardCompanion: " + error);
  if (!link_) throw std::invalid_argument("OffboardCompanion: no link");
}

void OffboardCompanion::setSetpoint(const EnuSetpoint& setpoint, std::uint32_t time_boot_ms, double now_s) {
  setpoint_ = setpointMessageOf(setpoint, time_boot_ms, options_.vehicle_system);
  setpoint_set_s_ = now_s;
}

void OffboardCompanion::sendOdometry(const EnuOdometry& estimate, std::uint64_t time_usec, double now_s) {
  link_->send(externalVisionOf(estimate, time_usec), now_s);
  ++status_.odometry_sent;
}

void OffboardCompanion::update(double now_s) {
  receive(now_s, 0.0);
  if (now_s >= next_heartbeat_s_) {
    next_heartbeat_s_ = now_s + 1.0;
    Heartbeat heartbeat;
    heartbeat.type = kMavTypeOnboardController;
    heartbeat.autopilot = kMavAutopilotInvalid;
    heartbeat.system_status = kMavStateActive;
    link_->send(heartbeat, now_s);
  }
  const bool fresh = setpoint_ && now_s - setpoint_set_s_ <= options_.max_setpoint_age_s;
  if (fresh && now_s >= next_setpoint_s_) {
    // On the rate's grid while the caller keeps up; after a pause from now, without a burst.
    const double period_s = 1.0 / options_.setpoint_rate_hz;
    next_setpoint_s_ = now_s - next_setpoint_s_ > period_s ? now_s + period_s : next_setpoint_s_ + period_s;
    link_->send(*setpoint_, now_s);
    ++status_.setpoints_sent;
    if (!stream_start_s_) stream_start_s_ = now_s;
  }
  advanceHandshake(now_s);
}

void OffboardCompanion::receive(double now_s, double wait_s) {
  for (const Frame& frame : link_->poll(now_s, wait_s)) {
    // The autopilot only: a camera or gimbal of the same system sends heartbeats too.
    if (frame.header.system_id != options_.vehicle_system || frame.header.component_id != kCompIdAutopilot) continue;
    if (const std::optional<Heartbeat> heartbeat = decodeMessage<Heartbeat>(frame, link_->catalog())) {
      status_.vehicle_mode = heartbeat->custom_mode;
      status_.armed = (heartbeat->base_mode & kModeFlagSafetyArmed) != 0;
    }
    const std::optional<CommandAck> ack = decodeMessage<CommandAck>(frame, link_->catalog());
    if (!ack || !forUs(*ack)) continue;
    if (ack->command == kCmdDoSetMode) mode_ack_ = ack->result;
    if (ack->result != kResultAccepted) status_.last_refusal = fmt::format("command {} refused (MAV_RESULT {})", ack->command, ack->result);
    if (ack->command == kCmdDoSetMode && ack->result == kResultAccepted && status_.phase == OffboardPhase::kRequesting) {
      status_.vehicle_mode = kOffboardMode;  // news before the next 1 Hz heartbeat brings it
    }
    // The only ARM_DISARM this end sends arms.
    if (ack->command == kCmdComponentArmDisarm && ack->result == kResultAccepted) status_.armed = true;
  }
}

// An acknowledgement of this end's command: addressed to it, or to nobody (MAVLink 1's).
bool OffboardCompanion::forUs(const CommandAck& ack) const {
  const bool addressed = ack.target_system != 0 || ack.target_component != 0;
  return !addressed || (ack.target_system == link_->systemId() && ack.target_component == link_->componentId());
}

void OffboardCompanion::advanceHandshake(double now_s) {
  if (!status_.vehicle_mode) return;  // kNoVehicle
  if (status_.phase == OffboardPhase::kLeftOffboard) return;  // for good
  if (inOffboard(status_.vehicle_mode)) was_offboard_ = true;
  if (status_.armed) was_armed_ = true;
  const bool disarmed_after_armed = was_armed_ && !status_.armed;
  if (was_offboard_ && (!inOffboard(status_.vehicle_mode) || disarmed_after_armed)) {
    status_.phase = OffboardPhase::kLeftOffboard;
    return;
  }
  if (was_offboard_) {
    const bool armed_enough = status_.armed || !options_.arm;
    status_.phase = armed_enough ? OffboardPhase::kOffboard : OffboardPhase::kArming;
    if (!armed_enough && now_s >= next_request_s_) {
      next_request_s_ = now_s + options_.retry_s;
      link_->send(armCommand(true, options_.vehicle_system), now_s);
    }
    return;
  }
  const bool fresh = setpoint_ && now_s - setpoint_set_s_ <= options_.max_setpoint_age_s;
  if (!fresh) stream_start_s_.reset();  // the request waits for a second of live stream again
  const bool streamed = fresh && stream_start_s_ && now_s - *stream_start_s_ >= options_.stream_before_offboard_s;
  status_.phase = streamed ? OffboardPhase::kRequesting : OffboardPhase::kStreaming;
  if (!streamed || now_s < next_request_s_) return;
  next_request_s_ = now_s + options_.retry_s;
  link_->send(setModeCommand(Px4MainMode::kOffboard, Px4AutoMode::kNone, options_.vehicle_system), now_s);
}

bool OffboardCompanion::hold(double now_s, double timeout_s, const std::function<double()>& clock) {
  if (!status_.vehicle_mode) return false;  // nobody to tell
  receive(now_s, 0.0);  // answers to earlier requests (an OFFBOARD retry) are not the hold's
  const double end = now_s + timeout_s;
  for (double t = now_s; t < end; t = clock()) {
    mode_ack_.reset();
    link_->send(setModeCommand(Px4MainMode::kAuto, Px4AutoMode::kLoiter, options_.vehicle_system), t);
    const double retry = t + options_.retry_s;
    while (!mode_ack_ && clock() < retry) receive(clock(), 0.01);
    if (mode_ack_) return *mode_ack_ == kResultAccepted;
  }
  return false;
}

}  // namespace quadtrack::mavlink
