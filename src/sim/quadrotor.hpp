#pragma once
// Rigid-body quadrotor in the X configuration, world ENU and body FLU. Four rotors, each a
// thrust f = k_f ω² along body +z and a reaction torque ±k_m ω² about it, driven through a
// first-order motor lag; linear drag on the body-frame velocity (rotor drag); Newton-Euler
// for the body. Integrated by classical RK4 in steps of at most 1 ms with the quaternion
// renormalised after each. Not modelled: rotor gyroscopic and spin-up reaction torques,
// blade flapping, ground effect, wind.
//
// Rotor order, counter-clockwise seen from above starting front-left:
//   0 front-left (+x, +y), 1 back-left (−x, +y), 2 back-right (−x, −y), 3 front-right (+x, −y).
// Rotors 0 and 2 spin clockwise seen from above, so their reaction torque on the body is
// +z (yaw left); rotors 1 and 3 spin counter-clockwise and push −z.

#include <array>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sim/body_kinematics.hpp"

namespace quadtrack::sim {

/// Standard gravity used by the simulator, m/s².
inline constexpr double kGravity_m_s2 = 9.81;

/// Physical parameters of an X-configuration quadrotor; defaults: a 1.5 kg indoor vehicle
/// with 10-inch propellers (the class of the paper's platform).
struct QuadrotorParameters {
  double mass_kg = 1.5;  ///< with battery and the camera payload
  /// Principal moments of inertia about body x, y, z, kg m². A flat frame obeys the
  /// perpendicular-axis theorem, J_zz ≈ J_xx + J_yy: 0.055 ≈ 2 · 0.029.
  Eigen::Vector3d inertia_diag_kg_m2{0.029, 0.029, 0.055};
  /// Distance from the centre of mass to each rotor axis, m (a 460 mm diagonal frame).
  double arm_length_m = 0.23;
  /// k_f, rotor thrust per squared speed, N/(rad/s)². With ω_max = 1000 rad/s the four rotors
  /// give 30 N, twice the 14.7 N weight: hover at 49 % of full thrust, at ω ≈ 700 rad/s.
  double thrust_coefficient = 7.5e-6;
  /// k_m, reaction torque per squared speed, N m/(rad/s)²; k_m/k_f = 0.016 m, typical of
  /// plastic 10-inch propellers.
  double drag_torque_coefficient = 1.2e-7;
  /// First-order lag from commanded to actual rotor speed, s (ESC + motor + propeller
  /// inertia of this size measure 20-40 ms).
  double motor_time_constant_s = 0.025;
  /// Lowest rotor speed, rad/s: ESC idle, ~10 % of full speed.
  double min_rotor_speed_rad_s = 100.0;
  /// Highest rotor speed, rad/s (≈ 9500 rpm, a 10-inch propeller on a 4S pack).
  double max_rotor_speed_rad_s = 1000.0;
  /// Linear drag on the body-frame velocity, N/(m/s) per body axis: F_drag = −D v_body.
  /// Mass-normalised 0.23 1/s horizontally, the order measured for rotor drag of small
  /// quadrotors; the fuselage alone makes the vertical term smaller.
  Eigen::Vector3d linear_drag_n_s_m{0.35, 0.35, 0.15};
  double gravity_m_s2 = kGravity_m_s2;  ///< magnitude of g, m/s² (acts along world −z)

  /// False, with a message naming the field, unless every value is finite and in range.
  bool isValid(std::string* error) const;
};

/// Full state of the vehicle.
struct QuadrotorState {
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();  ///< position of the centre of mass, m
  Eigen::Vector3d v_world = Eigen::Vector3d::Zero();  ///< velocity, m/s
  Eigen::Quaterniond q_world_body = Eigen::Quaterniond::Identity();
  Eigen::Vector3d omega_body = Eigen::Vector3d::Zero();     ///< body rate, rad/s
  Eigen::Vector4d rotor_speeds = Eigen::Vector4d::Zero();   ///< actual rotor speeds, rad/s
};

/// Time derivatives of a QuadrotorState and the forces behind them.
struct QuadrotorDerivatives {
  Eigen::Vector3d a_world = Eigen::Vector3d::Zero();              ///< v̇, m/s²
  Eigen::Vector3d alpha_body = Eigen::Vector3d::Zero();           ///< ω̇, rad/s²
  Eigen::Vector4d rotor_accelerations = Eigen::Vector4d::Zero();  ///< rad/s²
  /// (F_thrust + F_drag)/m in body axes, m/s²: equals Rᵀ(a_world − g_world).
  Eigen::Vector3d specific_force_body = Eigen::Vector3d::Zero();
  Eigen::Vector3d torque_body_nm = Eigen::Vector3d::Zero();  ///< rotor torques about the CoM
  double thrust_n = 0.0;                                     ///< collective rotor thrust
};

/// Rotor axis positions in body axes, m, in the rotor order above.
std::array<Eigen::Vector3d, 4> rotorPositionsBody(const QuadrotorParameters& parameters);

/// Sign of each rotor's reaction torque about body z (+1 for rotors 0 and 2).
Eigen::Vector4d rotorYawSigns();

/// The 4×4 matrix A with [T, τx, τy, τz]ᵀ = A f for rotor thrusts f (N); invertible.
Eigen::Matrix4d allocationMatrix(const QuadrotorParameters& parameters);

/// The rotor speed at which the four rotors together carry the weight, rad/s.
double hoverRotorSpeed(const QuadrotorParameters& parameters);

/// At rest at p_world, level with the given yaw, rotors at hover speed.
QuadrotorState hoverState(const QuadrotorParameters& parameters, const Eigen::Vector3d& p_world, double yaw_rad);

/// True when every component of the state is finite.
bool isFinite(const QuadrotorState& state);

/// The IMU-relevant motion of a state with its derivatives.
BodyKinematics bodyKinematics(const QuadrotorState& state, const QuadrotorDerivatives& derivatives);

/// Integrator of the rigid-body and motor equations; holds no state between calls.
class QuadrotorDynamics {
 public:
  /// Largest internal RK4 step, s; step() splits longer intervals evenly.
  static constexpr double kMaxStep_s = 1e-3;

  /// parameters must satisfy isValid (checked by assert in debug builds).
  explicit QuadrotorDynamics(QuadrotorParameters parameters = {});

  /// Derivatives at state with the rotor speed commands held (clamped to the rotor limits;
  /// a non-finite command counts as the minimum speed).
  QuadrotorDerivatives derivatives(const QuadrotorState& state, const Eigen::Vector4d& rotor_speed_commands) const;

  /// The state dt_s later with the commands held constant (zero-order hold); RK4 in
  /// ceil(dt_s / 1 ms) equal steps. dt_s ≤ 0 or non-finite returns the state unchanged.
  QuadrotorState step(const QuadrotorState& state, const Eigen::Vector4d& rotor_speed_commands, double dt_s) const;

  /// The parameters the dynamics were built with.
  const QuadrotorParameters& parameters() const { return parameters_; }

 private:
  /// One RK4 step of length h with already clamped commands.
  QuadrotorState rk4Step(const QuadrotorState& state, const Eigen::Vector4d& commands, double h) const;

  QuadrotorParameters parameters_;
  Eigen::Matrix4d allocation_;  ///< allocationMatrix(parameters_)
};

}  // namespace quadtrack::sim
