#pragma once
// Flatness-based tracking controller on SE(3) (Lee, Leok & McClamroch 2010; Mellinger &
// Kumar 2011): position, velocity, acceleration and jerk of the reference in; collective
// thrust, desired attitude and body-rate feed-forward out, for an attitude loop such as
// sim::AttitudeController or PX4's.
//
//   force:     F = m (a_ref + K_p e_p + K_v e_v + g e_z) + R D Rᵀ v_ref,  e_p = p_ref − p,
//              e_v = v_ref − v; the last term cancels the rotor drag −R D Rᵀ v (optional).
//   limits:    F_z into [T_min, T_max]; the horizontal part scaled down (direction kept) to
//              at most F_z tan(θ_max) and to what |F| ≤ T_max leaves: altitude before
//              position, as PX4 does.
//   attitude:  b3 = F/|F|; y_c = (−sin ψ, cos ψ, 0), b1 = y_c × b3/|y_c × b3|, b2 = b3 × b1.
//              b1 ⟂ y_c makes the Z-Y-X yaw of R_d exactly ψ, and |y_c × b3| ≥ b3_z ≥
//              cos θ_max > 0, so the tilt limit keeps the construction well conditioned.
//   thrust:    T = F · (R e_z), on the current body z (Lee et al.): a vehicle still turning
//              towards b3 does not push hard the wrong way; clamped to [T_min, T_max].
//   rates:     the reference part of F changes at Ḟ = m j_ref + R D Rᵀ a_ref, so
//              ḃ3 = h = (Ḟ − (b3·Ḟ) b3)/|F| (Mellinger and Kumar's (m/|F|)(j − (b3·j) b3)
//              for D = 0), p = −h·b2, q = h·b1, and from d/dt(b1·y_c) = 0 the exact
//              r = (ψ̇ b1·x_c + q b3·y_c)/(b2·y_c), x_c = (cos ψ, sin ψ, 0). Mellinger and
//              Kumar's r = ψ̇ e_z·b3 is this formula's value only when b3·y_c = 0.
//              p and q are left out while a limit is active: they belong to the reference's
//              b3, which the limited b3 no longer follows.
//
// The yaw ψ, ψ̇ the attitude is built from are arguments, not the reference's: the yaw is
// closed by YawController (see yaw_controller.hpp for how the two are combined). Ḟ leaves
// out the rotation of R D Rᵀ, which vanishes for an isotropic D and is otherwise of the
// order (D_xy − D_z) |ω| |v|: 0.02 N on the tests' 1 m/s circle, against D |a| = 0.35 N.

#include <string>

#include <Eigen/Core>

#include "control/flat_reference.hpp"

namespace quadtrack::control {

/// Gains and limits of GeometricController. Defaults suit the 1.5 kg vehicle of
/// sim::QuadrotorParameters (30 N of rotor thrust at full speed).
///
/// Gains: each axis of the ideal closed loop is ë + K_v ė + K_p e = 0. It is tuned
/// critically damped (ζ = 1: no overshoot) at ω_n = 2.5 rad/s, K_p = ω_n², K_v = 2ζω_n.
/// 2.5 rad/s is 6× below the attitude loop's pole pair (15 rad/s, ζ 0.9, in
/// sim::AttitudeController): with that pair in the loop, the linear cascade still has no
/// step overshoot and settles (2 %) in 2.46 s instead of 2.33 s. And a 1 m step's first
/// demand K_p · 1 m = 6.25 m/s² stays inside the tilt limit (g tan θ_max = 6.7 m/s²), so
/// such steps stay linear.
struct GeometricControllerOptions {
  double mass_kg = 1.5;
  double gravity_m_s2 = 9.81;
  Eigen::Vector3d position_gain_1_s2{6.25, 6.25, 6.25};  ///< K_p, world x, y, z
  Eigen::Vector3d velocity_gain_1_s{5.0, 5.0, 5.0};      ///< K_v, world x, y, z
  /// D, the linear rotor drag to compensate, N/(m/s) per body axis (as
  /// sim::QuadrotorParameters::linear_drag_n_s_m); 0 turns the compensation off.
  Eigen::Vector3d rotor_drag_n_s_m = Eigen::Vector3d::Zero();
  /// θ_max, largest angle of the thrust from world z (34°): g tan θ_max = 6.7 m/s² of
  /// horizontal acceleration, the planner's 3 m/s² (the scenario's limit) and as much again
  /// for feedback, at a thrust of m g / cos θ_max = 18 N.
  double max_tilt_rad = 0.6;
  /// T_min, N: 10 % of full thrust keeps the rotors well above idle, and so keeps attitude
  /// authority, in a fast descent (PX4's MPC_THR_MIN is 12 %).
  double min_thrust_n = 3.0;
  /// T_max, N: 90 % of full thrust leaves the mixer rotor range for attitude torque.
  double max_thrust_n = 27.0;

  /// False, with a message naming the field, unless values are finite, gains ≥ 0,
  /// 0 < θ_max < π/2 and 0 < T_min < m g < T_max.
  bool isValid(std::string* error) const;
};

/// The tracking controller; stateless, so update() may be called at any rate.
class GeometricController {
 public:
  /// options must satisfy isValid (checked by assert in debug builds).
  explicit GeometricController(GeometricControllerOptions options = {});

  /// The command that tracks reference's position, velocity, acceleration and jerk with
  /// the heading yaw_rad turning at yaw_rate_rad_s (reference.yaw_* are not used here).
  /// A non-finite input gives valid = false and the safe hover: thrust m g, level, the
  /// current heading (0 when that is unknown), no feed-forward.
  ControlCommand update(const VehicleState& state, const FlatReference& reference, double yaw_rad,
                        double yaw_rate_rad_s) const;

  /// The gains and limits in use.
  const GeometricControllerOptions& options() const { return options_; }

 private:
  /// The force F with the thrust and tilt limits applied, and which of them acted.
  struct LimitedForce {
    Eigen::Vector3d force_world_n = Eigen::Vector3d::Zero();
    bool thrust_limited = false;
    bool tilt_limited = false;
  };

  /// Applies the limits to F: F_z first, then the horizontal part.
  LimitedForce limitForce(const Eigen::Vector3d& force_world_n) const;

  /// The command for an unusable input (see update()).
  ControlCommand safeHover(const VehicleState& state) const;

  GeometricControllerOptions options_;
};

}  // namespace quadtrack::control
