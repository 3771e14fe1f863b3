#include "system/simulated_vehicle.hpp"

#include <cmath>

#include "control/reference_follower.hpp"
#include "system/sim_setup.hpp"

namespace quadtrack::system {

SimulatedVehicle::SimulatedVehicle(const scenario::Scenario& scenario, const TrackingLoopOptions& options)
    : parameters_(quadrotorFor(scenario)),
      dynamics_(parameters_),
      attitude_(parameters_),
      geometric_(geometricControllerOptionsFor(parameters_, options.min_thrust_fraction, options.max_thrust_fraction)),
      state_(sim::hoverState(parameters_, scenario.uav.start_position, scenario.uav.start_yaw)),
      rotor_commands_(state_.rotor_speeds),
      control_ns_(std::llround(1e9 / options.control_rate_hz)),
      inner_ns_(std::llround(1e9 / options.inner_loop_rate_hz)) {}

void SimulatedVehicle::fly(const control::VehicleState& estimate, const control::FlatReference& reference) {
  const double dt_s = controlPeriod_s();
  const control::ControlCommand command = control::followReference(geometric_, yaw_, estimate, reference, dt_s);
  sim::AttitudeSetpoint setpoint;
  setpoint.collective_thrust_n = command.collective_thrust_n;
  setpoint.q_world_body_desired = command.q_world_body_desired;
  setpoint.omega_body_feedforward = command.omega_body_feedforward;
  for (std::int64_t t = 0; t < control_ns_ && !diverged_; t += inner_ns_) {
    const double dt_inner_s = static_cast<double>(inner_ns_) * 1e-9;
    rotor_commands_ = attitude_.updateAttitude(state_, setpoint, dt_inner_s).mixer.rotor_speed_commands;
    const sim::QuadrotorState next = dynamics_.step(state_, rotor_commands_, dt_inner_s);
    if (!sim::isFinite(next)) {
      diverged_ = true;
      break;
    }
    state_ = next;
  }
  time_ns_ += control_ns_;
}

void SimulatedVehicle::rest() {
  state_.v_world.setZero();
  state_.omega_body.setZero();
  state_.rotor_speeds.setZero();
  rotor_commands_.setZero();
  yaw_.reset();
  time_ns_ += control_ns_;
}

control::VehicleState SimulatedVehicle::truth() const {
  return {state_.p_world, state_.v_world, state_.q_world_body, state_.omega_body};
}

sim::BodyKinematics SimulatedVehicle::kinematics() const {
  if (rotor_commands_.isZero() && state_.rotor_speeds.isZero()) {
    // Resting on the ground: the floor carries the weight.
    sim::BodyKinematics resting;
    resting.q_world_body = state_.q_world_body;
    resting.specific_force_body = state_.q_world_body.conjugate() * Eigen::Vector3d(0.0, 0.0, parameters_.gravity_m_s2);
    return resting;
  }
  return sim::bodyKinematics(state_, dynamics_.derivatives(state_, rotor_commands_));
}

Eigen::Vector3d SimulatedVehicle::accelerationWorld() const {
  if (rotor_commands_.isZero() && state_.rotor_speeds.isZero()) return Eigen::Vector3d::Zero();
  return dynamics_.derivatives(state_, rotor_commands_).a_world;
}

}  // namespace quadtrack::system
