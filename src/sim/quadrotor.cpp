#include "sim/quadrotor.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "common/validation.hpp"

namespace quadtrack::sim {
namespace {

using common::isPositiveFinite;
using common::reportInvalid;

// The integrated state as one vector: p(3), v(3), q coefficients x y z w (4), ω(3), rotors(4).
using PackedState = Eigen::Matrix<double, 17, 1>;

PackedState pack(const QuadrotorState& s) {
  PackedState x;
  x << s.p_world, s.v_world, s.q_world_body.coeffs(), s.omega_body, s.rotor_speeds;
  return x;
}

QuadrotorState unpack(const PackedState& x) {
  QuadrotorState s;
  s.p_world = x.segment<3>(0);
  s.v_world = x.segment<3>(3);
  s.q_world_body.coeffs() = x.segment<4>(6);
  s.omega_body = x.segment<3>(10);
  s.rotor_speeds = x.segment<4>(13);
  return s;
}

// Clamps each command to the rotor limits; NaN means "motor off", i.e. the idle speed.
Eigen::Vector4d clampCommands(const QuadrotorParameters& p, const Eigen::Vector4d& commands) {
  Eigen::Vector4d out;
  for (int i = 0; i < 4; ++i) {
    const double c = std::isnan(commands(i)) ? p.min_rotor_speed_rad_s : commands(i);
    out(i) = std::clamp(c, p.min_rotor_speed_rad_s, p.max_rotor_speed_rad_s);
  }
  return out;
}

}  // namespace

bool QuadrotorParameters::isValid(std::string* error) const {
  if (!isPositiveFinite(mass_kg)) return reportInvalid(error, "mass_kg must be finite and > 0");
  if (!inertia_diag_kg_m2.allFinite() || (inertia_diag_kg_m2.array() <= 0.0).any())
    return reportInvalid(error, "inertia_diag_kg_m2 must be finite and > 0 on every axis");
  // Principal moments of a real body obey the triangle inequality J_i ≤ J_j + J_k.
  const Eigen::Vector3d& J = inertia_diag_kg_m2;
  if (J.x() > J.y() + J.z() || J.y() > J.x() + J.z() || J.z() > J.x() + J.y())
    return reportInvalid(error, "inertia_diag_kg_m2 violates the triangle inequality of a rigid body");
  if (!isPositiveFinite(arm_length_m)) return reportInvalid(error, "arm_length_m must be finite and > 0");
  if (!isPositiveFinite(thrust_coefficient)) return reportInvalid(error, "thrust_coefficient must be finite and > 0");
  if (!isPositiveFinite(drag_torque_coefficient))
    return reportInvalid(error, "drag_torque_coefficient must be finite and > 0");
  if (!isPositiveFinite(motor_time_constant_s))
    return reportInvalid(error, "motor_time_constant_s must be finite and > 0");
  if (!std::isfinite(min_rotor_speed_rad_s) || min_rotor_speed_rad_s < 0.0)
    return reportInvalid(error, "min_rotor_speed_rad_s must be finite and >= 0");
  if (!std::isfinite(max_rotor_speed_rad_s) || max_rotor_speed_rad_s <= min_rotor_speed_rad_s)
    return reportInvalid(error, "max_rotor_speed_rad_s must be finite and > min_rotor_speed_rad_s");
  if (!linear_drag_n_s_m.allFinite() || (linear_drag_n_s_m.array() < 0.0).any())
    return reportInvalid(error, "linear_drag_n_s_m must be finite and >= 0 on every axis");
  if (!isPositiveFinite(gravity_m_s2)) return reportInvalid(error, "gravity_m_s2 must be finite and > 0");
  const double max_thrust_n = 4.0 * thrust_coefficient * max_rotor_speed_rad_s * max_rotor_speed_rad_s;
  if (max_thrust_n <= mass_kg * gravity_m_s2)
    return reportInvalid(error, "max_rotor_speed_rad_s and thrust_coefficient cannot lift mass_kg");
  const double min_thrust_n = 4.0 * thrust_coefficient * min_rotor_speed_rad_s * min_rotor_speed_rad_s;
  if (min_thrust_n >= mass_kg * gravity_m_s2)
    return reportInvalid(error, "min_rotor_speed_rad_s gives more thrust than the weight: the vehicle cannot descend");
  return true;
}

std::array<Eigen::Vector3d, 4> rotorPositionsBody(const QuadrotorParameters& parameters) {
  // X configuration: the arms sit at ±45° from the body x axis.
  const double d = parameters.arm_length_m * std::sqrt(0.5);
  return {Eigen::Vector3d(d, d, 0.0), Eigen::Vector3d(-d, d, 0.0), Eigen::Vector3d(-d, -d, 0.0),
          Eigen::Vector3d(d, -d, 0.0)};
}

Eigen::Vector4d rotorYawSigns() { return Eigen::Vector4d(1.0, -1.0, 1.0, -1.0); }

Eigen::Matrix4d allocationMatrix(const QuadrotorParameters& parameters) {
  const std::array<Eigen::Vector3d, 4> r = rotorPositionsBody(parameters);
  const Eigen::Vector4d yaw_sign = rotorYawSigns();
  const double torque_per_thrust_m = parameters.drag_torque_coefficient / parameters.thrust_coefficient;
  Eigen::Matrix4d A;
  for (int i = 0; i < 4; ++i) {
    // τ = r × (0, 0, f) = (r_y f, −r_x f, 0), plus the rotor's reaction torque about z.
    A.col(i) << 1.0, r[i].y(), -r[i].x(), yaw_sign(i) * torque_per_thrust_m;
  }
  return A;
}

double hoverRotorSpeed(const QuadrotorParameters& parameters) {
  return std::sqrt(parameters.mass_kg * parameters.gravity_m_s2 / (4.0 * parameters.thrust_coefficient));
}

QuadrotorState hoverState(const QuadrotorParameters& parameters, const Eigen::Vector3d& p_world, double yaw_rad) {
  QuadrotorState state;
  state.p_world = p_world;
  state.q_world_body = Eigen::Quaterniond(Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()));
  state.rotor_speeds.setConstant(hoverRotorSpeed(parameters));
  return state;
}

bool isFinite(const QuadrotorState& state) {
  return state.p_world.allFinite() && state.v_world.allFinite() && state.q_world_body.coeffs().allFinite() &&
         state.omega_body.allFinite() && state.rotor_speeds.allFinite();
}

BodyKinematics bodyKinematics(const QuadrotorState& state, const QuadrotorDerivatives& derivatives) {
  BodyKinematics k;
  k.q_world_body = state.q_world_body.normalized();
  k.omega_body = state.omega_body;
  k.alpha_body = derivatives.alpha_body;
  k.specific_force_body = derivatives.specific_force_body;
  return k;
}

QuadrotorDynamics::QuadrotorDynamics(QuadrotorParameters parameters)
    : parameters_(std::move(parameters)), allocation_(allocationMatrix(parameters_)) {
  assert(parameters_.isValid(nullptr));
}

QuadrotorDerivatives QuadrotorDynamics::derivatives(const QuadrotorState& state,
                                                    const Eigen::Vector4d& rotor_speed_commands) const {
  const QuadrotorParameters& p = parameters_;
  const Eigen::Vector4d commands = clampCommands(p, rotor_speed_commands);
  // RK4 stages see quaternions a little off the unit sphere; the rotation uses the unit one.
  const Eigen::Matrix3d R_world_body = state.q_world_body.normalized().toRotationMatrix();
  const Eigen::Vector4d rotor_thrusts_n = p.thrust_coefficient * state.rotor_speeds.array().square().matrix();
  const Eigen::Vector4d wrench = allocation_ * rotor_thrusts_n;

  QuadrotorDerivatives d;
  d.thrust_n = wrench(0);
  d.torque_body_nm = wrench.tail<3>();
  const Eigen::Vector3d v_body = R_world_body.transpose() * state.v_world;
  const Eigen::Vector3d force_body_n = Eigen::Vector3d(0.0, 0.0, d.thrust_n) - p.linear_drag_n_s_m.cwiseProduct(v_body);
  d.specific_force_body = force_body_n / p.mass_kg;
  d.a_world = R_world_body * d.specific_force_body - Eigen::Vector3d(0.0, 0.0, p.gravity_m_s2);
  // Euler's equations in the principal axes: J ω̇ = τ − ω × J ω.
  const Eigen::Vector3d& J = p.inertia_diag_kg_m2;
  const Eigen::Vector3d& w = state.omega_body;
  d.alpha_body = (d.torque_body_nm - w.cross(J.cwiseProduct(w))).cwiseQuotient(J);
  d.rotor_accelerations = (commands - state.rotor_speeds) / p.motor_time_constant_s;
  return d;
}

QuadrotorState QuadrotorDynamics::rk4Step(const QuadrotorState& state, const Eigen::Vector4d& commands,
                                          double h) const {
  auto f = [&](const PackedState& x) {
    const QuadrotorState s = unpack(x);
    const QuadrotorDerivatives d = derivatives(s, commands);
    // q̇ = ½ q ⊗ (0, ω): the body rate acts on the right.
    const Eigen::Quaterniond q_dot_half = s.q_world_body * Eigen::Quaterniond(0.0, s.omega_body.x(), s.omega_body.y(),
                                                                              s.omega_body.z());
    PackedState dx;
    dx << s.v_world, d.a_world, 0.5 * q_dot_half.coeffs(), d.alpha_body, d.rotor_accelerations;
    return dx;
  };
  const PackedState x0 = pack(state);
  const PackedState k1 = f(x0);
  const PackedState k2 = f(x0 + 0.5 * h * k1);
  const PackedState k3 = f(x0 + 0.5 * h * k2);
  const PackedState k4 = f(x0 + h * k3);
  QuadrotorState next = unpack(x0 + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4));
  next.q_world_body.normalize();
  return next;
}

QuadrotorState QuadrotorDynamics::step(const QuadrotorState& state, const Eigen::Vector4d& rotor_speed_commands,
                                       double dt_s) const {
  if (!std::isfinite(dt_s) || dt_s <= 0.0) return state;
  const Eigen::Vector4d commands = clampCommands(parameters_, rotor_speed_commands);
  // The relative slack keeps dt = k·1 ms, computed with rounding, at k steps rather than k + 1.
  const int steps = std::max(1, static_cast<int>(std::ceil(dt_s / kMaxStep_s * (1.0 - 1e-12))));
  const double h = dt_s / steps;
  QuadrotorState s = state;
  for (int i = 0; i < steps; ++i) s = rk4Step(s, commands, h);
  return s;
}

}  // namespace quadtrack::sim
