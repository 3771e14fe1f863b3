#pragma once
// The companion's side of the offboard link, as the loop's Vehicle (system/vehicle.hpp):
// the vehicle's truth from its telemetry (LOCAL_POSITION_NED for the position and velocity,
// HIL_STATE_QUATERNION for the attitude, rates and accelerations: what a simulator sends,
// and what `quadtrack sitl` sends), and each control period's flat reference sent as
// SET_POSITION_TARGET_LOCAL_NED (position, velocity, acceleration feed-forward, yaw, yaw
// rate) at 50 Hz, the loop's estimate as ODOMETRY (external vision for PX4's EKF2) at the
// camera rate, HEARTBEAT as an onboard controller at 1 Hz, TIMESYNC at 1 Hz. A period
// ends when the vehicle's truth for its end has arrived, so the loop runs at the vehicle's
// pace; when the telemetry stops for 0.5 s the loop waits (it stops tracking) and says so,
// and resumes when it is back; whenever the vehicle has left OFFBOARD (a warm-up or a
// lost link stopped the stream), it is asked again. Destroyed, it asks the vehicle to hold.

#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "mavlink/connection.hpp"
#include "mavlink/messages.hpp"
#include "scenario/scenario.hpp"
#include "system/vehicle.hpp"

namespace quadtrack::apps {

/// The vehicle behind a MAVLink link.
class MavlinkVehicle final : public system::Vehicle {
 public:
  /// `say` reports what happens on the link (connected, telemetry lost, back, ...).
  MavlinkVehicle(std::unique_ptr<mavlink::Connection> link, const scenario::Scenario& scenario,
                 std::function<void(const std::string&)> say);
  ~MavlinkVehicle() override;

  /// Waits for the vehicle's telemetry, streams hold setpoints for a second, then asks for
  /// OFFBOARD and arms (each until acknowledged, retried every 0.5 s); false with *error
  /// when the vehicle does not answer within timeout_s.
  bool connect(double timeout_s, std::string* error);

  const sim::QuadrotorState& state() const override { return state_; }
  sim::BodyKinematics kinematics() const override { return kinematics_; }
  Eigen::Vector3d accelerationWorld() const override;
  void fly(std::int64_t t_ns, std::int64_t period_ns, const control::VehicleState& estimate,
           const control::FlatReference& reference, system::ImuTicks* imu) override;

  /// Asks the vehicle to hold where it is (the companion leaving: Ctrl-C, the end).
  void hold();
  /// Setpoints sent so far.
  std::uint64_t setpointsSent() const { return setpoints_sent_; }

 private:
  double now() const;
  // Reads the link for up to wait_s; true when a new truth arrived.
  bool receive(double wait_s);
  void keepAlive();
  void sendSetpoint(const mavlink::SetPositionTargetLocalNed& setpoint);
  // Sends the command until its acknowledgement (retried every 0.5 s); its result, or none.
  std::optional<std::uint8_t> command(const mavlink::CommandLong& command, double timeout_s);
  mavlink::SetPositionTargetLocalNed holdSetpoint() const;
  // Asks for OFFBOARD again (at most once a second) when the heartbeat says the vehicle
  // left it (it holds when setpoints stopped: a warm-up, a lost link).
  void requestOffboardIfLeft();

  std::unique_ptr<mavlink::Connection> link_;
  std::function<void(const std::string&)> say_;
  double start_wall_s_;
  Eigen::Vector4d hover_rotor_speeds_;
  double gravity_m_s2_;
  sim::QuadrotorState state_;
  sim::BodyKinematics kinematics_;
  std::optional<std::int64_t> truth_time_us_;  // vehicle clock of state_
  std::optional<std::int64_t> origin_us_;      // vehicle clock at the loop's t = 0
  std::optional<mavlink::LocalPositionNed> position_;
  std::optional<mavlink::Heartbeat> heartbeat_;
  std::optional<mavlink::CommandAck> ack_;
  double last_truth_wall_s_ = 0.0;
  double next_heartbeat_wall_s_ = 0.0;
  double next_offboard_request_wall_s_ = 0.0;
  double last_setpoint_wall_s_ = 0.0;
  std::int64_t next_setpoint_ns_ = 0;
  std::int64_t next_odometry_ns_ = 0;
  std::uint64_t setpoints_sent_ = 0;
  mavlink::SetPositionTargetLocalNed last_setpoint_;
};

}  // namespace quadtrack::apps
