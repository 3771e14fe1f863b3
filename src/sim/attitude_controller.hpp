#pragma once
// The inner loop that stands in for PX4's multicopter attitude and rate controllers:
// collective thrust + desired attitude (or body rates) in, rotor speed commands out.
//
//   attitude P:  ω_sp = K_att ⊙ Log(q⁻¹ q_sp) + ω_ff, clipped to the rate limits
//   rate PID:    α_sp = K_p ⊙ (ω_sp − ω) + ∫K_i ⊙ (ω_sp − ω) dt − K_d ⊙ ω̇   (D on measurement)
//   torque:      τ = J α_sp + ω × J ω
//   mixer:       rotor thrusts from the inverse allocation, desaturated with the priority
//                roll/pitch torque > collective thrust > yaw torque, then ω = √(f/k_f).
//
// Default gains come from the linearised axis J θ̈ = τ with the motor lag τ_m:
// τ_m s³ + (1 + K_d) s² + K_p s + K_p K_att = 0. Roll/pitch (K_att 7, K_p 33, K_d 0.67,
// τ_m 25 ms) put a pole pair at ωn ≈ 15 rad/s, ζ ≈ 0.9 and a real pole at ≈ −39 rad/s: a
// 20° step settles (2 %) in ≈ 4/(ζ ωn) ≈ 0.3 s with < 1 % overshoot. Yaw, whose torque
// authority is ~20× smaller, is tuned slower (K_att 3, K_p 12) and has no D term.

#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sim/quadrotor.hpp"

namespace quadtrack::sim {

/// Gains and limits of AttitudeController (per body axis x, y, z).
struct AttitudeControllerOptions {
  Eigen::Vector3d attitude_gain_1_s{7.0, 7.0, 3.0};     ///< K_att: rate setpoint per rad of error
  Eigen::Vector3d rate_p_gain_1_s{33.0, 33.0, 12.0};    ///< K_p: rad/s² per rad/s of rate error
  /// K_i: rad/s² per rad of integrated error. Only model errors need it (the torque law
  /// inverts the exact rigid body); its PI zero K_i/K_p (1.2 rad/s roll/pitch, 2 rad/s yaw)
  /// sits well below the loops, so the slow tail it adds after a transient is small.
  Eigen::Vector3d rate_i_gain_1_s2{40.0, 40.0, 24.0};
  Eigen::Vector3d rate_d_gain{0.67, 0.67, 0.0};         ///< K_d: rad/s² per rad/s² (dimensionless)
  /// Largest rate setpoint, rad/s: PX4's defaults (220°/s roll and pitch, 200°/s yaw).
  Eigen::Vector3d max_rate_rad_s{3.84, 3.84, 3.49};
  /// Bound on the integral's contribution to α_sp, rad/s² (anti-windup).
  Eigen::Vector3d integral_limit_rad_s2{10.0, 10.0, 3.0};
  /// Cut-off of the first-order filter on the finite-difference ω̇ of the D term, Hz; far
  /// above the 15 rad/s (2.4 Hz) loop so its lag costs little phase.
  double derivative_cutoff_hz = 80.0;

  /// False, with a message naming the field, unless gains are finite and ≥ 0, limits > 0.
  bool isValid(std::string* error) const;
};

/// Collective thrust and desired attitude (PX4's attitude setpoint).
struct AttitudeSetpoint {
  double collective_thrust_n = 0.0;  ///< along body +z, N
  Eigen::Quaterniond q_world_body_desired = Eigen::Quaterniond::Identity();
  Eigen::Vector3d omega_body_feedforward = Eigen::Vector3d::Zero();  ///< added to ω_sp, rad/s
};

/// Collective thrust and desired body rates (PX4's rate setpoint).
struct RateSetpoint {
  double collective_thrust_n = 0.0;                               ///< along body +z, N
  Eigen::Vector3d omega_body_desired = Eigen::Vector3d::Zero();  ///< rad/s
};

/// What the mixer could realise of a thrust and torque demand.
struct MixerOutput {
  Eigen::Vector4d rotor_speed_commands = Eigen::Vector4d::Zero();  ///< rad/s, within the limits
  Eigen::Vector4d rotor_thrusts_n = Eigen::Vector4d::Zero();
  double thrust_n = 0.0;                                    ///< collective thrust realised
  Eigen::Vector3d torque_body_nm = Eigen::Vector3d::Zero();  ///< torque realised
  bool saturated = false;                                   ///< any part of the demand was cut
};

/// Allocation of collective thrust and body torque to the four rotors of an X quadrotor.
class QuadrotorMixer {
 public:
  explicit QuadrotorMixer(const QuadrotorParameters& parameters);

  /// Rotor commands for the demand; when it is infeasible, first the yaw torque is clipped,
  /// then the collective thrust shifted, then roll/pitch torque scaled (direction kept).
  /// Non-finite inputs count as zero.
  MixerOutput allocate(double thrust_n, const Eigen::Vector3d& torque_body_nm) const;

 private:
  QuadrotorParameters parameters_;
  Eigen::Matrix4d allocation_;          ///< allocationMatrix(parameters_)
  Eigen::Matrix4d allocation_inverse_;  ///< rotor thrusts per unit [T, τx, τy, τz]
  double min_rotor_thrust_n_ = 0.0;
  double max_rotor_thrust_n_ = 0.0;
};

/// Internal signals of one controller update, for logging and tests.
struct InnerLoopOutput {
  MixerOutput mixer;
  Eigen::Vector3d omega_body_setpoint = Eigen::Vector3d::Zero();  ///< ω_sp, rad/s
  Eigen::Vector3d torque_body_demand_nm = Eigen::Vector3d::Zero();  ///< τ before the mixer
};

/// Cascaded attitude → rate → torque → mixer loop; keeps the rate integral and the D-term
/// filter between calls, so call it once per control period with that period's dt.
class AttitudeController {
 public:
  /// options must satisfy isValid (checked by assert in debug builds).
  explicit AttitudeController(const QuadrotorParameters& parameters, AttitudeControllerOptions options = {});

  /// One update from the attitude setpoint. A non-finite thrust counts as 0 and a
  /// non-finite attitude as the current one.
  InnerLoopOutput updateAttitude(const QuadrotorState& state, const AttitudeSetpoint& setpoint, double dt_s);

  /// One update from the rate setpoint (rates clipped to the limits; non-finite as 0).
  InnerLoopOutput updateRates(const QuadrotorState& state, const RateSetpoint& setpoint, double dt_s);

  /// Forgets the integral and the derivative history.
  void reset();

  /// The gains and limits in use.
  const AttitudeControllerOptions& options() const { return options_; }

 private:
  /// The rate filter's estimate of ω̇, updated with the new measurement.
  Eigen::Vector3d updateRateDerivative(const Eigen::Vector3d& omega_body, double dt_s);

  QuadrotorParameters parameters_;
  AttitudeControllerOptions options_;
  QuadrotorMixer mixer_;
  Eigen::Vector3d integral_rad_s2_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d previous_omega_body_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d omega_dot_filtered_ = Eigen::Vector3d::Zero();
  bool has_previous_ = false;
};

}  // namespace quadtrack::sim
