#pragma once
// The vehicle the closed loop flies, seen from the loop: its true state (what the cameras
// and the metrics see) and one control period of flight towards a flat reference. In one
// process it is the simulator (simulated_vehicle.hpp); behind a MAVLink link it is a
// PX4-like vehicle or PX4 itself, whose own loops follow the reference.

#include <cstdint>
#include <string>

#include <Eigen/Core>

#include "control/flat_reference.hpp"
#include "sim/body_kinematics.hpp"
#include "sim/quadrotor.hpp"

namespace quadtrack::system {

/// The IMU's part of a flight step: when its next tick is, and its reading at a tick.
class ImuTicks {
 public:
  virtual ~ImuTicks() = default;
  /// Loop time of the next tick, ns.
  virtual std::int64_t nextTickNs() const = 0;
  /// The vehicle at the tick (its state and accelerations); the tick's schedule advances.
  virtual void tick(std::int64_t t_ns, const sim::QuadrotorState& state, const sim::BodyKinematics& kinematics) = 0;
};

/// A vehicle flown by the loop.
class Vehicle {
 public:
  virtual ~Vehicle() = default;

  /// The true state now.
  virtual const sim::QuadrotorState& state() const = 0;
  /// The true accelerations now: specific force and angular acceleration in the body.
  virtual sim::BodyKinematics kinematics() const = 0;
  /// The true linear acceleration now, world frame, m/s².
  virtual Eigen::Vector3d accelerationWorld() const = 0;
  /// Flies [t_ns, t_ns + period_ns] towards `reference` (its yaw_rad and yaw_rate_rad_s the
  /// heading wanted), the position loop closed on `estimate`; every IMU tick in
  /// (t_ns, t_ns + period_ns] is served to `imu` (null: none) on the way.
  virtual void fly(std::int64_t t_ns, std::int64_t period_ns, const control::VehicleState& estimate,
                   const control::FlatReference& reference, ImuTicks* imu) = 0;
  /// Called once per control period of the estimator's warm-up (before the flight): the
  /// vehicle is to hold where it is. The simulator's state is simply held; a vehicle on a
  /// link keeps its setpoint stream (and so its offboard mode) alive.
  virtual void holdDuringWarmUp() {}
  /// Why the vehicle can no longer be flown ("" while it can): a link whose telemetry
  /// stayed away, a stop requested while waiting for it. The loop then ends its run.
  virtual std::string lostReason() const { return {}; }
};

}  // namespace quadtrack::system
