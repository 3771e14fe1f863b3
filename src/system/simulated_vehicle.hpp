#pragma once
// The simulated quadrotor with the flight controller's loops below the planner: the
// geometric position controller with the PD yaw loop (control/reference_follower.hpp), the
// attitude controller and mixer at the inner-loop rate, and the rigid-body dynamics with
// motor lag. `quadtrack sitl` flies it as a PX4-like vehicle behind MAVLink; it is built
// from the scenario exactly as the one-process loop builds its vehicle.

#include <cstdint>

#include <Eigen/Core>

#include "control/flat_reference.hpp"
#include "control/geometric_controller.hpp"
#include "control/yaw_controller.hpp"
#include "scenario/scenario.hpp"
#include "sim/attitude_controller.hpp"
#include "sim/body_kinematics.hpp"
#include "sim/quadrotor.hpp"
#include "system/tracking_loop.hpp"

namespace quadtrack::system {

/// The vehicle, hovering at the scenario's start when made.
class SimulatedVehicle {
 public:
  /// Rates and thrust limits from options (control_rate_hz, inner_loop_rate_hz,
  /// min/max_thrust_fraction, which must be valid), the airframe from the scenario.
  SimulatedVehicle(const scenario::Scenario& scenario, const TrackingLoopOptions& options);

  /// One control period: `reference` (with its heading) flown on `estimate`.
  void fly(const control::VehicleState& estimate, const control::FlatReference& reference);
  /// One control period resting where it is, motors off (landed and disarmed).
  void rest();

  const sim::QuadrotorState& state() const { return state_; }
  /// The true state in the form a controller's estimate takes.
  control::VehicleState truth() const;
  /// The true accelerations now: specific force and angular acceleration in the body.
  sim::BodyKinematics kinematics() const;
  /// The true linear acceleration now, world frame, m/s².
  Eigen::Vector3d accelerationWorld() const;
  double time_s() const { return static_cast<double>(time_ns_) * 1e-9; }
  double controlPeriod_s() const { return static_cast<double>(control_ns_) * 1e-9; }
  /// True once the state is no longer finite (the vehicle then stays as it was).
  bool diverged() const { return diverged_; }

 private:
  sim::QuadrotorParameters parameters_;
  sim::QuadrotorDynamics dynamics_;
  sim::AttitudeController attitude_;
  control::GeometricController geometric_;
  control::YawController yaw_;
  sim::QuadrotorState state_;
  Eigen::Vector4d rotor_commands_ = Eigen::Vector4d::Zero();
  std::int64_t control_ns_;
  std::int64_t inner_ns_;
  std::int64_t time_ns_ = 0;
  bool diverged_ = false;
};

}  // namespace quadtrack::system
