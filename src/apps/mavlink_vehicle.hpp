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
// and resumes when it is back, from the vehicle's newest time; whenever the vehicle has
// left OFFBOARD (a warm-up or a lost link stopped the stream), it is asked again.
// Destroyed, it asks the vehicle to hold.

#include <atomic>
#include <deque>
#include <functional>
#include <map>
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
  /// `say` reports what happens on the link (connected, telemetry lost, back, ...); `stop`
  /// (may be null) ends every wait when set.
  MavlinkVehicle(std::unique_ptr<mavlink::Connection> link, const scenario::Scenario& scenario,
                 const std::atomic<bool>* stop, std::function<void(const std::string&)> say);
  ~MavlinkVehicle() override;

  /// Waits for the vehicle's telemetry, streams hold setpoints for a second, then asks for
  /// OFFBOARD and arms (each until acknowledged, retried every 0.5 s); false with *error
  /// when the vehicle does not answer within timeout_s.
  bool connect(double timeout_s, std::string* error);

  const sim::QuadrotorState& state() const override { return current_.state; }
  sim::BodyKinematics kinematics() const override { return current_.kinematics; }
  Eigen::Vector3d accelerationWorld() const override;
  void fly(std::int64_t t_ns, std::int64_t period_ns, const control::VehicleState& estimate,
           const control::FlatReference& reference, system::ImuTicks* imu) override;
  /// Reads the link and streams hold setpoints (50 Hz of wall time), without waiting.
  void holdDuringWarmUp() override;
  std::string lostReason() const override { return lost_reason_; }

  /// Asks the vehicle to hold where it is (the companion leaving: Ctrl-C, the end).
  void hold();
 private:
  // The vehicle's clock minus ours, from TIMESYNC (the answer of shortest round trip).
  struct ClockOffset {
    std::int64_t offset_ns = 0;
    std::int64_t round_trip_ns = 0;
  };
  double now() const;
  // Reads the link for up to wait_s; true when a new truth arrived.
  bool receive(double wait_s);
  bool addSample(std::uint32_t ms);
  void keepAlive();
  void noteTimesync(const mavlink::Timesync& sync);
  void sendSetpoint(const mavlink::SetPositionTargetLocalNed& setpoint);
  // Sends the command until its acknowledgement (retried every 0.5 s); its result, or none
  // (also when a stop is requested and the wait is interruptible).
  std::optional<std::uint8_t> command(const mavlink::CommandLong& command, double timeout_s, bool interruptible = true);
  mavlink::SetPositionTargetLocalNed holdSetpoint() const;
  // Asks for OFFBOARD again (at most four times a second) when the vehicle holds after a gap
  // in our own stream (a stall, the loop's set-up): never from a mode a pilot, a ground
  // station or a failsafe chose (POSCTL, LAND, RTL, ...).
  void requestOffboardIfLeft();
  // The last setpoint's position, still: what a stalled stream repeats.
  mavlink::SetPositionTargetLocalNed stillSetpoint() const;
  bool stopRequested() const { return stop_ != nullptr && stop_->load(); }

  // The vehicle's truth at one time of its clock.
  struct TruthSample {
    std::int64_t time_us = 0;
    sim::QuadrotorState state;
    sim::BodyKinematics kinematics;
  };
  // The last sample at or before time_us of the vehicle's clock (the first when none is):
  // the sensors see the vehicle as it was at the loop's time even when the loop runs late.
  const TruthSample& sampleAt(std::int64_t time_us) const;
  void sayIfLate(std::int64_t loop_time_us);

  std::unique_ptr<mavlink::Connection> link_;
  const std::atomic<bool>* stop_;
  std::function<void(const std::string&)> say_;
  std::string lost_reason_;
  bool reengage_ = true;  // our stream had a gap since OFFBOARD was last accepted (or never was)
  // LOCAL_POSITION_NED and HIL_STATE_QUATERNION of one instant are paired by their ms.
  std::map<std::uint32_t, mavlink::LocalPositionNed> positions_by_ms_;
  std::map<std::uint32_t, mavlink::HilStateQuaternion> attitudes_by_ms_;
  std::uint64_t unpaired_ = 0;
  double start_wall_s_;
  Eigen::Vector4d hover_rotor_speeds_;
  double gravity_m_s2_;
  std::deque<TruthSample> history_;           // the last seconds of truth, by time
  TruthSample current_;                        // at the loop's time
  std::optional<std::int64_t> truth_time_us_;  // vehicle clock of the newest sample
  double next_lateness_report_wall_s_ = 0.0;
  std::optional<std::int64_t> origin_us_;      // vehicle clock at the loop's t = 0
  std::optional<mavlink::Heartbeat> heartbeat_;
  std::optional<std::uint32_t> custom_mode_;     // the vehicle's mode: its heartbeat, or an accepted change
  std::optional<std::uint32_t> requested_mode_;  // of the last DO_SET_MODE sent
  std::optional<mavlink::CommandAck> ack_;
  double last_truth_wall_s_ = 0.0;
  double next_heartbeat_wall_s_ = 0.0;
  double next_offboard_request_wall_s_ = 0.0;
  double last_setpoint_wall_s_ = 0.0;
  std::int64_t next_setpoint_ns_ = 0;
  std::int64_t next_odometry_ns_ = 0;
  mavlink::SetPositionTargetLocalNed last_setpoint_;
  std::optional<ClockOffset> timesync_;
};

}  // namespace quadtrack::apps
