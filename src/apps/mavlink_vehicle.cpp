#include "apps/mavlink_vehicle.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <fmt/format.h>

#include "common/rotation.hpp"
#include "mavlink/ned_enu.hpp"
#include "mavlink/offboard_messages.hpp"
#include "mavlink/px4_modes.hpp"
#include "system/sim_setup.hpp"

namespace quadtrack::apps {
namespace {

namespace mav = quadtrack::mavlink;

constexpr double kTelemetryTimeout_s = 0.5;
constexpr std::int64_t kSetpointPeriodNs = 20'000'000;   // 50 Hz
constexpr double kRetry_s = 0.5;
// The last setpoint's position is repeated when the loop has sent none for this long (a stall).
constexpr double kStalledStream_s = 0.1;
// A gap in our stream this long may have made the vehicle hold (0.5 s: PX4's COM_OF_LOSS_T).
constexpr double kStreamGap_s = 0.3;
// Without telemetry this long the vehicle is given up.
constexpr double kGiveUp_s = 10.0;
constexpr std::uint8_t kVehicleSystem = 1;
constexpr std::int64_t kHistory_us = 2'000'000;  // truth kept behind the loop's time

double wallSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

mav::CommandLong setMode(mav::Px4MainMode main, mav::Px4AutoMode sub = mav::Px4AutoMode::kNone) {
  return mav::setModeCommand(main, sub, kVehicleSystem);
}

}  // namespace

MavlinkVehicle::MavlinkVehicle(std::unique_ptr<mav::Connection> link, const scenario::Scenario& scenario,
                               const std::atomic<bool>* stop, std::function<void(const std::string&)> say)
    : link_(std::move(link)), stop_(stop), say_(std::move(say)), start_wall_s_(wallSeconds()) {
  const sim::QuadrotorParameters quadrotor = system::quadrotorFor(scenario);
  const sim::QuadrotorState hover = sim::hoverState(quadrotor, scenario.uav.start_position, scenario.uav.start_yaw);
  hover_rotor_speeds_ = hover.rotor_speeds;  // what the IMU's vibration model needs; no message carries it
  gravity_m_s2_ = quadrotor.gravity_m_s2;
  current_.state = hover;
}

MavlinkVehicle::~MavlinkVehicle() {
  hold();
  if (unpaired_ > 0) say_(fmt::format("{} truth messages came without their other half (a lossy link) and were not used", unpaired_));
  if (timesync_) {
    say_(fmt::format("timesync: the vehicle's clock is {:.6f} s ahead of ours (round trip {:.2f} ms)",
                     static_cast<double>(timesync_->offset_ns) * 1e-9, static_cast<double>(timesync_->round_trip_ns) * 1e-6));
  }
}

double MavlinkVehicle::now() const { return wallSeconds() - start_wall_s_; }

bool MavlinkVehicle::receive(double wait_s) {
  bool fresh = false;
  const mav::MessageCatalog& catalog = link_->catalog();
  for (const mav::Frame& frame : link_->poll(now(), wait_s)) {
    // The autopilot only: a camera or gimbal of the same system sends heartbeats too.
    if (frame.header.system_id != kVehicleSystem || frame.header.component_id != mav::kCompIdAutopilot) continue;
    if (auto heartbeat = mav::decodeMessage<mav::Heartbeat>(frame, catalog)) {
      heartbeat_ = heartbeat;
      custom_mode_ = heartbeat->custom_mode;
    }
    if (auto ack = mav::decodeMessage<mav::CommandAck>(frame, catalog)) {
      ack_ = ack;
      // An accepted mode change is news before the next 1 Hz heartbeat brings it.
      if (ack->command == mav::kCmdDoSetMode && ack->result == mav::kResultAccepted && requested_mode_) {
        custom_mode_ = *requested_mode_;
        if (mav::px4MainModeOf(*requested_mode_) == static_cast<std::uint8_t>(mav::Px4MainMode::kOffboard)) reengage_ = false;
      }
    }
    if (auto sync = mav::decodeMessage<mav::Timesync>(frame, catalog)) noteTimesync(*sync);
    std::optional<std::uint32_t> ms;
    if (auto position = mav::decodeMessage<mav::LocalPositionNed>(frame, catalog)) {
      ms = position->time_boot_ms;
      positions_by_ms_[*ms] = *position;
    }
    if (auto truth = mav::decodeMessage<mav::HilStateQuaternion>(frame, catalog)) {
      ms = static_cast<std::uint32_t>(truth->time_usec / 1000);
      attitudes_by_ms_[*ms] = *truth;
    }
    if (ms && addSample(*ms)) fresh = true;
  }
  return fresh;
}

// A truth sample from the position and the attitude of instant `ms`, once both are here
// and newer than the last sample; older halves are dropped (and counted when unpaired).
bool MavlinkVehicle::addSample(std::uint32_t ms) {
  const auto position = positions_by_ms_.find(ms);
  const auto attitude = attitudes_by_ms_.find(ms);
  if (position == positions_by_ms_.end() || attitude == attitudes_by_ms_.end()) return false;
  const mav::LocalPositionNed p = position->second;  // copies: dropUpTo erases them
  const mav::HilStateQuaternion truth = attitude->second;
  const auto time_us = static_cast<std::int64_t>(truth.time_usec);
  auto dropUpTo = [this](auto& halves, std::uint32_t last_ms) {
    for (auto it = halves.begin(); it != halves.end() && it->first <= last_ms;) {
      if (it->first < last_ms) ++unpaired_;
      it = halves.erase(it);
    }
  };
  dropUpTo(positions_by_ms_, ms);
  dropUpTo(attitudes_by_ms_, ms);
  if (truth_time_us_ && time_us <= *truth_time_us_) return false;  // late (a reordering link)
  const auto& q = truth.attitude_quaternion;
  TruthSample sample;
  sample.time_us = time_us;
  sim::QuadrotorState& state = sample.state;
  state.p_world = mav::enuFromNed(Eigen::Vector3d(p.x, p.y, p.z));
  state.v_world = mav::enuFromNed(Eigen::Vector3d(p.vx, p.vy, p.vz));
  state.q_world_body = mav::enuFluFromNedFrd(Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized());
  state.omega_body = mav::fluFromFrd(Eigen::Vector3d(truth.rollspeed, truth.pitchspeed, truth.yawspeed));
  state.rotor_speeds = hover_rotor_speeds_;
  sample.kinematics.q_world_body = state.q_world_body;
  sample.kinematics.omega_body = state.omega_body;
  sample.kinematics.specific_force_body = mav::fluFromFrd(Eigen::Vector3d(truth.xacc, truth.yacc, truth.zacc) * mav::kMilliG_m_s2);
  history_.push_back(sample);
  if (!origin_us_) current_ = sample;  // before the flight (a VIO warm-up): the latest
  truth_time_us_ = time_us;
  last_truth_wall_s_ = now();
  return true;
}

// An answer to our request (ts1 our clock when sent, tc1 the vehicle's when answered): the
// offset of the vehicle's clock, assuming equal delays both ways; the answer with the
// shortest round trip is kept, its error bounded by half of that round trip.
void MavlinkVehicle::noteTimesync(const mav::Timesync& sync) {
  if (sync.tc1 == 0) {  // the vehicle's request (PX4 syncs with its companion too): answered
    mav::Timesync reply;
    reply.tc1 = static_cast<std::int64_t>(std::llround(now() * 1e9)) + 1;  // never 0: that marks a request
    reply.ts1 = sync.ts1;
    reply.target_system = kVehicleSystem;
    reply.target_component = mav::kCompIdAutopilot;
    link_->send(reply, now());
    return;
  }
  const auto now_ns = static_cast<std::int64_t>(std::llround(now() * 1e9));
  const std::int64_t round_trip_ns = now_ns - sync.ts1;
  if (round_trip_ns < 0 || (timesync_ && round_trip_ns >= timesync_->round_trip_ns)) return;
  timesync_ = ClockOffset{sync.tc1 - (sync.ts1 + now_ns) / 2, round_trip_ns};
}

void MavlinkVehicle::keepAlive() {
  if (now() < next_heartbeat_wall_s_) return;
  next_heartbeat_wall_s_ = now() + 1.0;
  mav::Heartbeat heartbeat;
  heartbeat.type = mav::kMavTypeOnboardController;
  heartbeat.autopilot = mav::kMavAutopilotInvalid;
  heartbeat.system_status = mav::kMavStateActive;
  link_->send(heartbeat, now());
  mav::Timesync sync;
  sync.ts1 = static_cast<std::int64_t>(std::llround(now() * 1e9));
  sync.target_system = kVehicleSystem;
  sync.target_component = mav::kCompIdAutopilot;
  link_->send(sync, now());
}

void MavlinkVehicle::sendSetpoint(const mav::SetPositionTargetLocalNed& setpoint) {
  // A gap the vehicle may have taken for a lost companion: it may re-engage after it.
  if (now() - last_setpoint_wall_s_ >= kStreamGap_s) reengage_ = true;
  last_setpoint_ = setpoint;
  last_setpoint_wall_s_ = now();
  link_->send(setpoint, now());
}

mav::SetPositionTargetLocalNed MavlinkVehicle::stillSetpoint() const {
  mav::SetPositionTargetLocalNed still = last_setpoint_;
  still.vx = still.vy = still.vz = 0.0f;
  still.afx = still.afy = still.afz = 0.0f;
  still.yaw_rate = 0.0f;
  return still;
}

const MavlinkVehicle::TruthSample& MavlinkVehicle::sampleAt(std::int64_t time_us) const {
  auto after = std::upper_bound(history_.begin(), history_.end(), time_us,
                                [](std::int64_t t, const TruthSample& sample) { return t < sample.time_us; });
  return after == history_.begin() ? history_.front() : *std::prev(after);
}

void MavlinkVehicle::sayIfLate(std::int64_t loop_time_us) {
  const double late_s = static_cast<double>(*truth_time_us_ - loop_time_us) * 1e-6;
  if (late_s < 0.2 || now() < next_lateness_report_wall_s_) return;
  next_lateness_report_wall_s_ = now() + 5.0;
  say_(fmt::format("the companion runs {:.2f} s behind the vehicle (slower than real time): its setpoints arrive late", late_s));
}

mav::SetPositionTargetLocalNed MavlinkVehicle::holdSetpoint() const {
  mav::SetPositionTargetLocalNed setpoint;
  setpoint.target_system = kVehicleSystem;
  setpoint.target_component = mav::kCompIdAutopilot;
  setpoint.coordinate_frame = mav::kFrameLocalNed;
  const Eigen::Vector3d p_ned = mav::nedFromEnu(current_.state.p_world);
  setpoint.x = static_cast<float>(p_ned.x()), setpoint.y = static_cast<float>(p_ned.y()), setpoint.z = static_cast<float>(p_ned.z());
  setpoint.yaw = static_cast<float>(mav::yawNedFromEnu(common::yawOf(current_.state.q_world_body)));
  return setpoint;
}

std::optional<std::uint8_t> MavlinkVehicle::command(const mav::CommandLong& command, double timeout_s, bool interruptible) {
  const double end = now() + timeout_s;
  if (command.command == mav::kCmdDoSetMode) {
    requested_mode_ = mav::px4CustomMode(static_cast<mav::Px4MainMode>(static_cast<std::uint8_t>(command.param2)),
                                          static_cast<mav::Px4AutoMode>(static_cast<std::uint8_t>(command.param3)));
  }
  mav::CommandLong attempt = command;
  while (now() < end) {
    ack_.reset();
    link_->send(attempt, now());
    const double retry = std::min(end, now() + kRetry_s);
    double next_setpoint = now();
    while (now() < retry && !(ack_ && ack_->command == command.command) && !(interruptible && stopRequested())) {
      if (now() >= next_setpoint) {  // the stream goes on: PX4 leaves OFFBOARD without it
        sendSetpoint(last_setpoint_);
        next_setpoint += 0.02;
      }
      receive(0.005);
      keepAlive();
    }
    if (ack_ && ack_->command == command.command) return ack_->result;
    attempt.confirmation = static_cast<std::uint8_t>(attempt.confirmation + 1);
  }
  return std::nullopt;
}

bool MavlinkVehicle::connect(double timeout_s, std::string* error) {
  const double end = now() + timeout_s;
  keepAlive();
  while ((!truth_time_us_ || !heartbeat_) && now() < end && !stopRequested()) {
    receive(0.05);
    keepAlive();
  }
  if (!truth_time_us_ || !heartbeat_) {
    *error = fmt::format("no telemetry (HEARTBEAT, LOCAL_POSITION_NED and HIL_STATE_QUATERNION) within {:.0f} s", timeout_s);
    return false;
  }
  say_(fmt::format("vehicle {} in {}", heartbeat_->autopilot == mav::kMavAutopilotPx4 ? "PX4" : "(not PX4)",
                   mav::px4ModeName(heartbeat_->custom_mode)));
  // PX4 accepts OFFBOARD only once setpoints stream: a second of holds first.
  last_setpoint_ = holdSetpoint();
  const double stream_end = now() + 1.0;
  for (double next = now(); now() < stream_end;) {
    if (now() >= next) {
      sendSetpoint(holdSetpoint());
      next += 0.02;  // 50 Hz, as in flight
    }
    receive(0.005);
    keepAlive();
  }
  const std::optional<std::uint8_t> offboard = command(setMode(mav::Px4MainMode::kOffboard), std::max(1.0, end - now()));
  if (offboard != mav::kResultAccepted) {
    *error = offboard ? fmt::format("OFFBOARD refused (MAV_RESULT {})", *offboard) : "OFFBOARD not acknowledged";
    return false;
  }
  const std::optional<std::uint8_t> armed = command(mav::armCommand(true, kVehicleSystem), std::max(1.0, end - now()));
  if (armed != mav::kResultAccepted) {
    *error = armed ? fmt::format("arming refused (MAV_RESULT {})", *armed) : "arming not acknowledged";
    return false;
  }
  say_("offboard and armed");
  return true;
}

Eigen::Vector3d MavlinkVehicle::accelerationWorld() const {
  return current_.state.q_world_body * current_.kinematics.specific_force_body + Eigen::Vector3d(0.0, 0.0, -gravity_m_s2_);
}

void MavlinkVehicle::fly(std::int64_t t_ns, std::int64_t period_ns, const control::VehicleState& estimate,
                         const control::FlatReference& reference, system::ImuTicks* imu) {
  if (!origin_us_) {
    // The loop's clock starts with the vehicle's latest truth (a VIO warm-up ran meanwhile).
    while (receive(0.0)) {
    }
    origin_us_ = *truth_time_us_ - t_ns / 1000;
  }
  requestOffboardIfLeft();
  if (t_ns >= next_setpoint_ns_) {
    const mav::EnuSetpoint wanted{reference.p_world, reference.v_world, reference.a_world, reference.yaw_rad,
                                  reference.yaw_rate_rad_s};
    const mav::SetPositionTargetLocalNed setpoint =
        mav::setpointMessageOf(wanted, static_cast<std::uint32_t>(t_ns / 1'000'000), kVehicleSystem);
    sendSetpoint(setpoint);
    next_setpoint_ns_ += kSetpointPeriodNs;
  }
  if (t_ns >= next_odometry_ns_) {
    // External vision for PX4's EKF2.
    const mav::EnuOdometry vision{estimate.p_world, estimate.q_world_body, estimate.v_world, estimate.omega_body};
    const mav::Odometry odometry = mav::externalVisionOf(vision, static_cast<std::uint64_t>(*origin_us_ + t_ns / 1000));
    link_->send(odometry, now());
    next_odometry_ns_ += 33'333'333;  // the cameras' 30 Hz
  }
  // The period ends with the vehicle's truth for its end; meanwhile the stream goes on.
  std::int64_t end_us = *origin_us_ + (t_ns + period_ns) / 1000;
  bool lost = false;
  while (*truth_time_us_ < end_us) {
    receive(0.005);
    keepAlive();
    // Only a stall (no telemetry) keeps the loop here for long: the stream goes on, still,
    // so that the vehicle neither drops out of offboard nor flies on a moving target.
    if (now() - last_setpoint_wall_s_ >= kStalledStream_s) sendSetpoint(stillSetpoint());
    if (stopRequested()) return;  // the loop ends at its next period
    if (now() - last_truth_wall_s_ > kGiveUp_s) {
      lost_reason_ = fmt::format("no telemetry for {:.0f} s: the vehicle is gone", kGiveUp_s);
      say_(lost_reason_);
      return;
    }
    if (!lost && now() - last_truth_wall_s_ > kTelemetryTimeout_s) {
      lost = true;
      say_(fmt::format("telemetry lost at t = {:.2f} s: tracking stops until it is back", static_cast<double>(t_ns) * 1e-9));
    }
  }
  if (lost) {
    // The vehicle's clock went on meanwhile: the loop goes on from its newest truth rather
    // than follow a second or more behind it.
    const std::int64_t skipped_us = *truth_time_us_ - end_us;
    origin_us_ = *origin_us_ + skipped_us;
    end_us = *truth_time_us_;
    say_(fmt::format("telemetry back: tracking resumes, {:.2f} s of the vehicle's time skipped", static_cast<double>(skipped_us) * 1e-6));
  }
  sayIfLate(end_us);
  // The IMU reads the vehicle at its ticks' times, the loop sees it at the period's end.
  while (imu != nullptr && imu->nextTickNs() <= t_ns + period_ns) {
    const TruthSample& sample = sampleAt(*origin_us_ + imu->nextTickNs() / 1000);
    imu->tick(imu->nextTickNs(), sample.state, sample.kinematics);
  }
  current_ = sampleAt(end_us);
  while (history_.size() > 2 && history_[1].time_us <= end_us - kHistory_us) history_.pop_front();
}

void MavlinkVehicle::holdDuringWarmUp() {
  receive(0.0);
  keepAlive();
  if (now() - last_setpoint_wall_s_ >= 0.02) sendSetpoint(last_setpoint_);
  requestOffboardIfLeft();
}

void MavlinkVehicle::requestOffboardIfLeft() {
  const bool holding = custom_mode_ && *custom_mode_ == mav::px4CustomMode(mav::Px4MainMode::kAuto, mav::Px4AutoMode::kLoiter);
  if (!holding || !reengage_ || now() < next_offboard_request_wall_s_) return;
  // Not waited for: the answer comes with the telemetry.
  next_offboard_request_wall_s_ = now() + 0.25;
  requested_mode_ = mav::px4CustomMode(mav::Px4MainMode::kOffboard);
  link_->send(setMode(mav::Px4MainMode::kOffboard), now());
}

void MavlinkVehicle::hold() {
  if (!link_ || !truth_time_us_) return;
  // Not interruptible: after Ctrl-C this is the one thing still to do.
  const std::optional<std::uint8_t> result = command(setMode(mav::Px4MainMode::kAuto, mav::Px4AutoMode::kLoiter), 2.0, false);
  say_(result == mav::kResultAccepted ? "the vehicle holds" : "the vehicle did not acknowledge the hold");
}

}  // namespace quadtrack::apps
