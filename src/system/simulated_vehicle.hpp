#pragma once
// The simulated quadrotor with the flight controller's loops below the planner: the
// geometric position controller with the PD yaw loop (control/reference_follower.hpp), the
// attitude controller and mixer at the inner-loop rate, and the rigid-body dynamics with
// motor lag. The one-process loop flies it, and `quadtrack sitl` flies it as a PX4-like
// vehicle behind MAVLink.

#include <cstdint>

#include <Eigen/Core>

#include "control/geometric_controller.hpp"
#include "control/yaw_controller.hpp"
#include "scenario/scenario.hpp"
#include "sim/attitude_controller.hpp"
#include "system/tracking_loop.hpp"
#include "system/vehicle.hpp"

namespace quadtrack::system {

/// The vehicle, hovering at the scenario's start when made.
class SimulatedVehicle final : public Vehicle {
 public:
  /// The rates and the thrust limits from options (control_rate_hz, inner_loop_rate_hz,
  /// min/max_thrust_fraction, which must be valid; fly's period is the control period),
  /// the airframe from the scenario.
  SimulatedVehicle(const scenario::Scenario& scenario, const TrackingLoopOptions& options);

  const sim::QuadrotorState& state() const override { return state_; }
  sim::BodyKinematics kinematics() const override;
  Eigen::Vector3d accelerationWorld() const override;
  void fly(std::int64_t t_ns, std::int64_t period_ns, const control::VehicleState& estimate,
           const control::FlatReference& reference, ImuTicks* imu) override;

  /// Rests where it is for a while, motors off (landed and disarmed).
  void rest();
  /// The true state in the form a controller's estimate takes.
  control::VehicleState truth() const;
  /// True once the state is no longer finite.
  bool diverged() const;

 private:
  // The dynamics from t0 to t1 with the rotor commands held, an IMU reading at each of its
  // ticks on the way (the RK4 sub-steps are at most 1 ms either way).
  void stepDynamics(std::int64_t t0_ns, std::int64_t t1_ns, ImuTicks* imu);

  sim::QuadrotorParameters parameters_;
  sim::QuadrotorDynamics dynamics_;
  sim::AttitudeController attitude_;
  control::GeometricController geometric_;
  control::YawController yaw_;
  sim::QuadrotorState state_;
  Eigen::Vector4d rotor_commands_ = Eigen::Vector4d::Zero();
  double control_dt_s_;  // the yaw loop's step, 1 / control_rate_hz
  std::int64_t inner_ns_;
};

}  // namespace quadtrack::system
