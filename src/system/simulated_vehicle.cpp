#include "system/simulated_vehicle.hpp"

#include <cmath>

#include "control/reference_follower.hpp"
#include "system/sim_setup.hpp"

namespace quadtrack::system {
namespace {

double secondsOf(std::int64_t t_ns) { return static_cast<double>(t_ns) * 1e-9; }

// Motors off and at rest (after rest()): the floor carries the weight.
bool restingOnTheFloor(const sim::QuadrotorState& state, const Eigen::Vector4d& rotor_commands) {
  return rotor_commands.isZero() && state.rotor_speeds.isZero() && state.v_world.isZero();
}

}  // namespace

SimulatedVehicle::SimulatedVehicle(const scenario::Scenario& scenario, const TrackingLoopOptions& options)
    : parameters_(quadrotorFor(scenario)),
      dynamics_(parameters_),
      attitude_(parameters_),
      geometric_(geometricControllerOptionsFor(parameters_, options.min_thrust_fraction, options.max_thrust_fraction)),
      state_(sim::hoverState(parameters_, scenario.uav.start_position, scenario.uav.start_yaw)),
      control_dt_s_(1.0 / options.control_rate_hz),
      inner_ns_(std::llround(1e9 / options.inner_loop_rate_hz)) {}

void SimulatedVehicle::fly(std::int64_t t_ns, std::int64_t period_ns, const control::VehicleState& estimate,
                           const control::FlatReference& reference, ImuTicks* imu) {
  const control::ControlCommand command = control::followReference(geometric_, yaw_, estimate, reference, control_dt_s_);
  sim::AttitudeSetpoint setpoint;
  setpoint.collective_thrust_n = command.collective_thrust_n;
  setpoint.q_world_body_desired = command.q_world_body_desired;
  setpoint.omega_body_feedforward = command.omega_body_feedforward;
  for (std::int64_t inner = 0; inner < period_ns; inner += inner_ns_) {
    rotor_commands_ = attitude_.updateAttitude(state_, setpoint, secondsOf(inner_ns_)).mixer.rotor_speed_commands;
    stepDynamics(t_ns + inner, t_ns + inner + inner_ns_, imu);
  }
}

void SimulatedVehicle::stepDynamics(std::int64_t t0_ns, std::int64_t t1_ns, ImuTicks* imu) {
  std::int64_t t_ns = t0_ns;
  while (imu != nullptr && imu->nextTickNs() <= t1_ns) {
    const std::int64_t tick_ns = imu->nextTickNs();
    if (tick_ns > t_ns) state_ = dynamics_.step(state_, rotor_commands_, secondsOf(tick_ns - t_ns));
    t_ns = tick_ns;
    imu->tick(t_ns, state_, kinematics());
  }
  if (t1_ns > t_ns) state_ = dynamics_.step(state_, rotor_commands_, secondsOf(t1_ns - t_ns));
}

void SimulatedVehicle::rest() {
  state_.v_world.setZero();
  state_.omega_body.setZero();
  state_.rotor_speeds.setZero();
  rotor_commands_.setZero();
  yaw_.reset();
}

control::VehicleState SimulatedVehicle::truth() const {
  return {state_.p_world, state_.v_world, state_.q_world_body, state_.omega_body};
}

bool SimulatedVehicle::diverged() const { return !sim::isFinite(state_); }

sim::BodyKinematics SimulatedVehicle::kinematics() const {
  if (restingOnTheFloor(state_, rotor_commands_)) {
    sim::BodyKinematics resting;
    resting.q_world_body = state_.q_world_body;
    resting.specific_force_body = state_.q_world_body.conjugate() * Eigen::Vector3d(0.0, 0.0, parameters_.gravity_m_s2);
    return resting;
  }
  return sim::bodyKinematics(state_, dynamics_.derivatives(state_, rotor_commands_));
}

Eigen::Vector3d SimulatedVehicle::accelerationWorld() const {
  if (restingOnTheFloor(state_, rotor_commands_)) return Eigen::Vector3d::Zero();
  return dynamics_.derivatives(state_, rotor_commands_).a_world;
}

}  // namespace quadtrack::system
