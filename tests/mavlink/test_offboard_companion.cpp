#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

#include "mavlink/codec.hpp"
#include "mavlink/connection.hpp"
#include "mavlink/ned_enu.hpp"
#include "mavlink/offboard_companion.hpp"
#include "mavlink/offboard_messages.hpp"
#include "mavlink/offboard_state_machine.hpp"

// The companion's non-blocking offboard handshake against the simulated vehicle's commander
// (OffboardStateMachine, PX4's rules) over a real loopback link, each end on its own thread
// and clock as a node and an autopilot are.

namespace quadtrack::mavlink {
namespace {

double wallSeconds() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

// The vehicle's end: its commander answers commands and setpoints, and heartbeats at 20 Hz.
class FakeVehicle {
 public:
  FakeVehicle() {
    std::string error;
    link_ = Connection::open({"127.0.0.1", 0, true}, {1, kCompIdAutopilot, {}, ""}, &error);
    if (!link_) throw std::runtime_error("the vehicle's link: " + error);
    commander_.startAirborne(state_);
    thread_ = std::thread([this] { serve(); });
  }
  ~FakeVehicle() {
    stop_ = true;
    thread_.join();
  }
  std::uint16_t port() const { return link_->localPort(); }
  // A pilot's mode change to POSCTL (the commander's own, as from a remote control).
  void pilotSetsPosition() {
    const std::lock_guard<std::mutex> lock(mutex_);
    commander_.handleCommand(setModeCommand(Px4MainMode::kPosition, Px4AutoMode::kNone, 1), now(), state_);
  }
  std::uint32_t mode() {
    const std::lock_guard<std::mutex> lock(mutex_);
    return commander_.customMode();
  }
  int offboardRequests() const { return offboard_requests_; }
  int setpoints() const { return setpoints_; }

 private:
  double now() const { return wallSeconds() - start_s_; }
  void serve() {
    double next_heartbeat = 0.0;
    while (!stop_) {
      const double t = now();
      for (const Frame& frame : link_->poll(t, 0.005)) {
        const std::lock_guard<std::mutex> lock(mutex_);
        if (const auto command = decodeMessage<CommandLong>(frame, link_->catalog())) {
          if (command->command == kCmdDoSetMode && static_cast<int>(command->param2) == static_cast<int>(Px4MainMode::kOffboard)) {
            ++offboard_requests_;
          }
          if (auto ack = commander_.handleCommand(*command, t, state_)) {
            ack->target_system = frame.header.system_id;  // as PX4 (and quadtrack sitl) address it
            ack->target_component = frame.header.component_id;
            link_->send(*ack, t);
          }
        }
        if (const auto setpoint = decodeMessage<SetPositionTargetLocalNed>(frame, link_->catalog())) {
          commander_.handleSetpoint(*setpoint, t);
          ++setpoints_;
        }
      }
      const std::lock_guard<std::mutex> lock(mutex_);
      commander_.update(t, state_);
      if (t >= next_heartbeat && link_->hasPeer()) {
        link_->send(commander_.heartbeat(), t);
        next_heartbeat = t + 0.05;
      }
    }
  }

  std::unique_ptr<Connection> link_;
  OffboardStateMachine commander_;
  VehicleState state_{Eigen::Vector3d(1, 2, -1.5), 0.0, false};
  std::mutex mutex_;
  std::thread thread_;
  std::atomic<bool> stop_{false};
  std::atomic<int> offboard_requests_{0};
  std::atomic<int> setpoints_{0};
  double start_s_ = wallSeconds();
};

// Runs the companion at 100 Hz for duration_s, streaming a still setpoint.
void runCompanion(OffboardCompanion& companion, double duration_s) {
  const double end = wallSeconds() + duration_s;
  EnuSetpoint still;
  still.p_world = enuFromNed(Eigen::Vector3d(1, 2, -1.5));
  while (wallSeconds() < end) {
    companion.setSetpoint(still, 0, wallSeconds());
    companion.update(wallSeconds());
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

TEST(OffboardCompanion, StreamsFirstThenEntersOffboardAndLeavesAPilotsModeAlone) {
  FakeVehicle vehicle;
  std::string error;
  auto link = Connection::open({"127.0.0.1", vehicle.port(), false}, {1, kCompIdOnboardComputer, {}, ""}, &error);
  ASSERT_NE(link, nullptr) << error;
  OffboardCompanion companion(std::move(link));
  EXPECT_EQ(companion.status().phase, OffboardPhase::kNoVehicle);
  // Within the first second it streams and does not ask yet (PX4 would refuse).
  runCompanion(companion, 0.6);
  EXPECT_EQ(companion.status().phase, OffboardPhase::kStreaming);
  EXPECT_EQ(vehicle.offboardRequests(), 0);
  EXPECT_NE(vehicle.mode(), px4CustomMode(Px4MainMode::kOffboard));
  // Then it asks, the vehicle accepts, and being armed already (airborne) it is in offboard.
  runCompanion(companion, 1.4);
  EXPECT_EQ(vehicle.mode(), px4CustomMode(Px4MainMode::kOffboard));
  EXPECT_EQ(companion.status().phase, OffboardPhase::kOffboard);
  EXPECT_TRUE(companion.status().armed);
  // The stream's rate: 50 Hz from a 100 Hz caller (2 s; the first and last may fall either side).
  EXPECT_NEAR(static_cast<double>(companion.status().setpoints_sent), 100.0, 6.0);
  EXPECT_GE(vehicle.setpoints(), static_cast<int>(companion.status().setpoints_sent) - 2);  // the loopback loses none
  // A pilot takes over: the companion notices and never asks for OFFBOARD again.
  const int requests = vehicle.offboardRequests();
  vehicle.pilotSetsPosition();
  runCompanion(companion, 1.0);
  EXPECT_EQ(companion.status().phase, OffboardPhase::kLeftOffboard);
  EXPECT_EQ(vehicle.offboardRequests(), requests);
  // (The simulated commander holds for POSCTL, as without a pilot's sticks.)
  EXPECT_EQ(vehicle.mode(), px4CustomMode(Px4MainMode::kAuto, Px4AutoMode::kLoiter));
  // The exit: a hold the vehicle acknowledges.
  EXPECT_TRUE(companion.hold(wallSeconds(), 2.0, wallSeconds));
}

TEST(OffboardCompanion, WithoutAVehicleItOnlyStreamsAndCannotHold) {
  std::string error;
  // A port nobody listens on.
  auto listener = Connection::open({"127.0.0.1", 0, true}, {1, kCompIdAutopilot, {}, ""}, &error);
  ASSERT_NE(listener, nullptr) << error;
  auto link = Connection::open({"127.0.0.1", listener->localPort(), false}, {1, kCompIdOnboardComputer, {}, ""}, &error);
  ASSERT_NE(link, nullptr) << error;
  OffboardCompanion companion(std::move(link));
  runCompanion(companion, 1.5);
  EXPECT_EQ(companion.status().phase, OffboardPhase::kNoVehicle);
  EXPECT_GT(companion.status().setpoints_sent, 50u);
  EXPECT_FALSE(companion.hold(wallSeconds(), 0.5, wallSeconds));
  // A caller that stops renewing its setpoint (no estimate) stops the stream after 0.2 s.
  const auto updateFor = [&](double duration_s) {
    const double end = wallSeconds() + duration_s;
    while (wallSeconds() < end) {
      companion.update(wallSeconds());
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  };
  updateFor(0.25);
  const std::uint64_t sent = companion.status().setpoints_sent;
  updateFor(0.5);
  EXPECT_EQ(companion.status().setpoints_sent, sent);
  EXPECT_THROW(OffboardCompanion(nullptr), std::invalid_argument);
  OffboardCompanionOptions bad;
  bad.setpoint_rate_hz = 0.0;
  EXPECT_FALSE(bad.isValid(&error));
  EXPECT_NE(error.find("setpoint_rate_hz"), std::string::npos);
}

}  // namespace
}  // namespace quadtrack::mavlink
