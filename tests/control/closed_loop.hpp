#pragma once
// The control module closed around the simulator, as the system layer wires it:
// GeometricController and YawController at 200 Hz (PX4's position loop runs at 50-250 Hz)
// over sim::AttitudeController and sim::QuadrotorDynamics at 1 kHz (its rate loop's rate),
// with the true state fed back.

#include <functional>

#include "common/angles.hpp"
#include "common/rotation.hpp"
#include "control/flat_reference.hpp"
#include "control/geometric_controller.hpp"
#include "control/yaw_controller.hpp"
#include "sim/attitude_controller.hpp"
#include "sim/quadrotor.hpp"

namespace quadtrack::test {

inline constexpr double kControlPeriod_s = 0.005;
inline constexpr int kInnerStepsPerPeriod = 5;  // 1 ms inner loop

/// The reference as a function of time, s.
using ReferenceFunction = std::function<control::FlatReference(double)>;

/// The vehicle state the controllers see: the simulator's truth.
inline control::VehicleState vehicleState(const sim::QuadrotorState& s) {
  return control::VehicleState{s.p_world, s.v_world, s.q_world_body, s.omega_body};
}

/// The outer loop's command copied into the simulator's attitude setpoint.
inline sim::AttitudeSetpoint attitudeSetpoint(const control::ControlCommand& command) {
  return sim::AttitudeSetpoint{command.collective_thrust_n, command.q_world_body_desired,
                               command.omega_body_feedforward};
}

/// One simulated vehicle under the full control stack.
class ClosedLoop {
 public:
  /// Default simulator vehicle and attitude loop, starting at start.
  ClosedLoop(const sim::QuadrotorState& start, const control::GeometricControllerOptions& geometric_options = {},
             const control::YawControllerOptions& yaw_options = {})
      : attitude_(dynamics_.parameters()), geometric_(geometric_options), yaw_(yaw_options), state_(start) {}

  /// One control period against the reference at the current time.
  void step(const ReferenceFunction& reference_at) {
    const control::FlatReference reference = reference_at(time_s_);
    const double yaw_rad = common::yawOf(state_.q_world_body);
    const double yaw_rate_rad_s = control::yawRateOf(state_.q_world_body, state_.omega_body);
    last_yaw_rate_command_rad_s_ =
        yaw_.update(yaw_rad, yaw_rate_rad_s, reference.yaw_rad, reference.yaw_rate_rad_s, kControlPeriod_s);
    last_command_ = geometric_.update(vehicleState(state_), reference,
                                      common::wrapAngle(yaw_rad + last_yaw_rate_command_rad_s_ * kControlPeriod_s),
                                      last_yaw_rate_command_rad_s_);
    const sim::AttitudeSetpoint setpoint = attitudeSetpoint(last_command_);
    constexpr double inner_dt_s = kControlPeriod_s / kInnerStepsPerPeriod;
    for (int i = 0; i < kInnerStepsPerPeriod; ++i) {
      const sim::InnerLoopOutput out = attitude_.updateAttitude(state_, setpoint, inner_dt_s);
      state_ = dynamics_.step(state_, out.mixer.rotor_speed_commands, inner_dt_s);
    }
    time_s_ += kControlPeriod_s;
  }

  const sim::QuadrotorState& state() const { return state_; }  ///< the true state now
  double time_s() const { return time_s_; }                     ///< simulated time, s
  /// What the outer loop sent during the last period.
  const control::ControlCommand& lastCommand() const { return last_command_; }
  double lastYawRateCommand() const { return last_yaw_rate_command_rad_s_; }  ///< r, rad/s

 private:
  sim::QuadrotorDynamics dynamics_;
  sim::AttitudeController attitude_;
  control::GeometricController geometric_;
  control::YawController yaw_;
  sim::QuadrotorState state_;
  control::ControlCommand last_command_;
  double last_yaw_rate_command_rad_s_ = 0.0;
  double time_s_ = 0.0;
};

/// A constant reference: hover at p_world with the given yaw.
inline ReferenceFunction hoverReference(const Eigen::Vector3d& p_world, double yaw_rad) {
  return [p_world, yaw_rad](double) {
    control::FlatReference r;
    r.p_world = p_world;
    r.yaw_rad = yaw_rad;
    return r;
  };
}

}  // namespace quadtrack::test
