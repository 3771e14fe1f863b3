#include <gtest/gtest.h>

#include <cmath>

#include "mavlink/offboard_state_machine.hpp"

namespace quadtrack::mavlink {
namespace {

CommandLong command(std::uint16_t id, float p1 = 0, float p2 = 0, float p3 = 0) {
  CommandLong c;
  c.target_system = 1;
  c.target_component = kCompIdAutopilot;
  c.command = id;
  c.param1 = p1;
  c.param2 = p2;
  c.param3 = p3;
  return c;
}
CommandLong arm() { return command(kCmdComponentArmDisarm, 1); }
CommandLong disarm(float force = 0) { return command(kCmdComponentArmDisarm, 0, force); }
CommandLong setMode(Px4MainMode main, Px4AutoMode sub = Px4AutoMode::kNone) {
  return command(kCmdDoSetMode, kModeFlagCustomModeEnabled, static_cast<float>(main), static_cast<float>(sub));
}

SetPositionTargetLocalNed setpoint(double x) {
  SetPositionTargetLocalNed s;
  s.target_system = 1;
  s.target_component = kCompIdAutopilot;
  s.x = static_cast<float>(x);
  s.z = -1.5f;
  s.vx = 0.5f;
  s.type_mask = type_mask::kIgnoreYawRate;
  return s;
}

std::uint8_t result(const std::optional<CommandAck>& ack) { return ack ? ack->result : 255; }

TEST(OffboardStateMachine, RefusesOffboardUntilSetpointsStreamAndArmsOnTheGround) {
  OffboardStateMachine vehicle;
  VehicleState ground;
  EXPECT_EQ(vehicle.target().kind, VehicleTarget::Kind::kIdle);
  EXPECT_EQ(result(vehicle.handleCommand(setMode(Px4MainMode::kOffboard), 0.0, ground)), kResultTemporarilyRejected);
  // 1 Hz is below PX4's 2 Hz.
  for (double t = 0.0; t < 3.0; t += 1.0) vehicle.handleSetpoint(setpoint(1.0), t);
  EXPECT_EQ(result(vehicle.handleCommand(setMode(Px4MainMode::kOffboard), 2.1, ground)), kResultTemporarilyRejected);
  // 50 Hz for 0.2 s: 10 setpoints within the last second, above the 2 needed.
  for (double t = 3.0; t < 3.2; t += 0.02) vehicle.handleSetpoint(setpoint(1.0), t);
  EXPECT_EQ(result(vehicle.handleCommand(setMode(Px4MainMode::kOffboard), 3.2, ground)), kResultAccepted);
  EXPECT_EQ(px4ModeName(vehicle.customMode()), "OFFBOARD");
  EXPECT_EQ(vehicle.target().kind, VehicleTarget::Kind::kIdle);  // not armed yet
  EXPECT_EQ(result(vehicle.handleCommand(arm(), 3.2, ground)), kResultAccepted);
  const VehicleTarget target = vehicle.target();
  EXPECT_EQ(target.kind, VehicleTarget::Kind::kOffboard);
  EXPECT_EQ(target.p_ned, Eigen::Vector3d(1.0, 0.0, -1.5));
  EXPECT_EQ(target.v_ned, Eigen::Vector3d(0.5, 0.0, 0.0));
  EXPECT_EQ(vehicle.heartbeat().base_mode & kModeFlagSafetyArmed, kModeFlagSafetyArmed);
  EXPECT_EQ(vehicle.heartbeat().custom_mode, px4CustomMode(Px4MainMode::kOffboard));
  EXPECT_EQ(vehicle.heartbeat().autopilot, kMavAutopilotPx4);
  EXPECT_EQ(vehicle.heartbeat().type, kMavTypeQuadrotor);
}

TEST(OffboardStateMachine, HoldsWhereItWasWhenSetpointsStopAndReentersWhenAsked) {
  OffboardStateMachine vehicle;
  VehicleState state;
  for (double t = 0.0; t < 1.0; t += 0.02) vehicle.handleSetpoint(setpoint(t), t);
  ASSERT_EQ(result(vehicle.handleCommand(setMode(Px4MainMode::kOffboard), 1.0, state)), kResultAccepted);
  ASSERT_EQ(result(vehicle.handleCommand(arm(), 1.0, state)), kResultAccepted);
  state.landed = false;
  state.p_ned = Eigen::Vector3d(2.0, 1.0, -1.5);
  state.yaw_ned = 0.7;
  EXPECT_TRUE(vehicle.update(1.4, state).empty());  // 0.42 s since the last setpoint
  EXPECT_EQ(vehicle.target().kind, VehicleTarget::Kind::kOffboard);
  const std::vector<std::string> events = vehicle.update(1.5, state);  // 0.52 s
  ASSERT_EQ(events.size(), 1u);
  EXPECT_NE(events[0].find("offboard lost"), std::string::npos);
  EXPECT_EQ(px4ModeName(vehicle.customMode()), "AUTO.LOITER");
  EXPECT_EQ(vehicle.target().kind, VehicleTarget::Kind::kHold);
  EXPECT_EQ(vehicle.target().p_ned, state.p_ned);
  EXPECT_EQ(vehicle.target().yaw_ned, 0.7);
  // The companion comes back: its stream first, then the mode.
  EXPECT_EQ(result(vehicle.handleCommand(setMode(Px4MainMode::kOffboard), 5.0, state)), kResultTemporarilyRejected);
  for (double t = 5.0; t < 5.5; t += 0.02) vehicle.handleSetpoint(setpoint(3.0), t);
  EXPECT_EQ(result(vehicle.handleCommand(setMode(Px4MainMode::kOffboard), 5.5, state)), kResultAccepted);
  EXPECT_EQ(vehicle.target().p_ned.x(), 3.0);
}

TEST(OffboardStateMachine, DisarmsOnlyOnTheGroundAndLandsOnRequest) {
  OffboardStateMachine vehicle;
  VehicleState state;
  ASSERT_EQ(result(vehicle.handleCommand(arm(), 0.0, state)), kResultAccepted);
  EXPECT_EQ(vehicle.target().kind, VehicleTarget::Kind::kHold);
  state.landed = false;
  state.p_ned = Eigen::Vector3d(0, 0, -2);
  EXPECT_EQ(result(vehicle.handleCommand(disarm(), 1.0, state)), kResultDenied);
  EXPECT_EQ(result(vehicle.handleCommand(arm(), 1.0, state)), kResultAccepted);  // already armed
  EXPECT_EQ(result(vehicle.handleCommand(command(kCmdNavLand), 1.0, state)), kResultAccepted);
  EXPECT_EQ(px4ModeName(vehicle.customMode()), "AUTO.LAND");
  EXPECT_EQ(vehicle.target().kind, VehicleTarget::Kind::kLand);
  EXPECT_GT(vehicle.target().v_ned.z(), 0.0);  // down
  EXPECT_TRUE(vehicle.update(2.0, state).empty());
  state.landed = true;
  EXPECT_EQ(vehicle.update(4.0, state), std::vector<std::string>{"landed: disarmed"});
  EXPECT_FALSE(vehicle.armed());
  // Forced disarm in the air.
  state.landed = true;
  ASSERT_EQ(result(vehicle.handleCommand(arm(), 5.0, state)), kResultAccepted);
  state.landed = false;
  EXPECT_EQ(result(vehicle.handleCommand(disarm(21196), 6.0, state)), kResultAccepted);
  EXPECT_FALSE(vehicle.armed());
  EXPECT_EQ(result(vehicle.handleCommand(arm(), 6.0, state)), kResultDenied);  // not in the air
}

TEST(OffboardStateMachine, AnswersOnlyItsOwnCommandsAndRefusesWhatItDoesNotKnow) {
  OffboardStateMachine vehicle;
  const VehicleState state;
  CommandLong other = arm();
  other.target_system = 7;
  EXPECT_FALSE(vehicle.handleCommand(other, 0.0, state).has_value());
  EXPECT_EQ(result(vehicle.handleCommand(command(511), 0.0, state)), kResultUnsupported);
  EXPECT_EQ(result(vehicle.handleCommand(setMode(Px4MainMode::kAcro), 0.0, state)), kResultUnsupported);
  EXPECT_EQ(result(vehicle.handleCommand(command(kCmdDoSetMode, 0, 6), 0.0, state)), kResultUnsupported);  // no custom flag
  EXPECT_EQ(result(vehicle.handleCommand(setMode(Px4MainMode::kAuto, Px4AutoMode::kLand), 0.0, state)), kResultDenied);
  // Parameters off the wire that are no mode at all: refused, not cast.
  for (const float bad : {NAN, -1.0f, 6.5f, 300.0f, INFINITY}) {
    EXPECT_EQ(result(vehicle.handleCommand(command(kCmdDoSetMode, 1, bad), 0.0, state)), kResultUnsupported) << bad;
    EXPECT_EQ(result(vehicle.handleCommand(command(kCmdDoSetMode, bad, 6), 0.0, state)), kResultUnsupported) << bad;
  }
  // A setpoint in another frame, one that leaves neither position nor velocity, or one that
  // keeps some axes of the position only, is not a stream.
  SetPositionTargetLocalNed body = setpoint(1.0);
  body.coordinate_frame = kFrameBodyFrd;
  SetPositionTargetLocalNed empty = setpoint(1.0);
  empty.type_mask = type_mask::kIgnorePosition | type_mask::kIgnoreVelocity;
  SetPositionTargetLocalNed no_z = setpoint(1.0);
  no_z.type_mask = 4;  // POSITION_TARGET_TYPEMASK_Z_IGNORE alone: some axes only
  for (double t = 0.0; t < 1.0; t += 0.02) {
    vehicle.handleSetpoint(body, t), vehicle.handleSetpoint(empty, t), vehicle.handleSetpoint(no_z, t);
  }
  EXPECT_FALSE(vehicle.streaming(1.0));
  std::string error;
  EXPECT_TRUE(OffboardStateMachineOptions{}.isValid(&error));
  OffboardStateMachineOptions bad;
  bad.stream_window_s = 0.1;
  EXPECT_FALSE(bad.isValid(&error));
  EXPECT_NE(error.find("stream_window_s"), std::string::npos);
}

TEST(OffboardStateMachine, TheTypeMaskChoosesWhatIsFollowed) {
  OffboardStateMachine vehicle;
  VehicleState state;
  state.yaw_ned = 0.3;
  ASSERT_EQ(result(vehicle.handleCommand(arm(), 0.0, state)), kResultAccepted);
  SetPositionTargetLocalNed velocity_only = setpoint(5.0);
  velocity_only.type_mask = type_mask::kIgnorePosition | type_mask::kIgnoreAcceleration | type_mask::kIgnoreYaw;
  velocity_only.afx = 9.0f;
  velocity_only.yaw_rate = 0.2f;
  for (double t = 0.0; t < 1.0; t += 0.02) vehicle.handleSetpoint(velocity_only, t);
  ASSERT_EQ(result(vehicle.handleCommand(setMode(Px4MainMode::kOffboard), 1.0, state)), kResultAccepted);
  const VehicleTarget target = vehicle.target();
  EXPECT_FALSE(target.use_position);
  EXPECT_EQ(target.v_ned.x(), 0.5);
  EXPECT_EQ(target.a_ned, Eigen::Vector3d::Zero());  // ignored
  EXPECT_EQ(target.yaw_ned, 0.3);                    // ignored: the yaw held when armed
  EXPECT_FLOAT_EQ(target.yaw_rate_ned, 0.2);
}

}  // namespace
}  // namespace quadtrack::mavlink
