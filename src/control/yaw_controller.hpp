#pragma once
// The paper's yaw loop (section III-D: the yaw's control effort is independent of the 3D
// position, so a PD controller closes it): a yaw-rate command from the heading error,
//
//   e = wrap(ψ_ref − ψ)  (the short way round, so 3.0 → −3.0 rad turns +0.28 rad),
//   r = ψ̇_ref + K_p e + K_d ė,  ė = ψ̇_ref − ψ̇ low-passed at f_c,  clipped to ±r_max.
//
// ė is taken from the measured yaw rate rather than differenced from e: it needs no
// unwrapping and has no lag besides its filter's.
//
// How it is combined with GeometricController in one control period dt:
//   ψ   = common::yawOf(q),  ψ̇ = yawRateOf(q, ω)
//   r   = yaw.update(ψ, ψ̇, reference.yaw_rad, reference.yaw_rate_rad_s, dt)
//   cmd = geometric.update(state, reference, common::wrapAngle(ψ + r dt), r)
// The desired attitude's heading is the measured one advanced by one period of r, so the
// attitude loop's own yaw error stays ≈ r dt and the yaw follows the rate r (fed forward
// as the body z rate): the yaw is closed by this PD loop, not by the attitude loop's P.
//
// Default gains: with a rate loop that follows r with the lag τ_i, the heading error obeys
// τ_i ë + (1 + K_d) ė + K_p e = 0. For τ_i → 0 it decays with τ_ψ = (1 + K_d)/K_p =
// 0.64 s (K_p 2.5 1/s, K_d 0.6), fast against the bearing rate of a slow ground target;
// K_d = 0.6 keeps it overdamped (no overshoot) for τ_i up to (1 + K_d)²/(4 K_p) = 0.26 s,
// 2.5× the ≈ 0.1 s of sim::AttitudeController's yaw rate loop, whose small yaw torque
// authority makes yaw the slowest axis of any quadrotor. (Around that PI rate loop the poles
// are real, at −1.36, −2.97 and −14.9 rad/s, and ∫e dt/e₀ after a step is still
// (1 + K_d)/K_p = 0.64 s, as for any rate loop of unit static gain.)

#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace quadtrack::control {

/// Gains and limits of YawController.
struct YawControllerOptions {
  double proportional_gain_1_s = 2.5;  ///< K_p: rad/s of command per rad of heading error
  double derivative_gain = 0.6;        ///< K_d: rad/s of command per rad/s of rate error
  /// r_max, rad/s (86°/s): below the 200°/s yaw rate limit of PX4 and the simulator's
  /// attitude loop, so that the rate limit acting is this one; slow enough that the
  /// stereo cameras do not blur.
  double max_yaw_rate_rad_s = 1.5;
  /// f_c, Hz: first-order low-pass on ė against gyro noise; its lag 1/(2π f_c) = 8 ms is
  /// small against the rate loop's ≈ 0.1 s.
  double derivative_cutoff_hz = 20.0;

  /// False, with a message naming the field, unless gains are finite and ≥ 0 and the
  /// limit and cut-off are finite and > 0.
  bool isValid(std::string* error) const;
};

/// The PD yaw loop; keeps the ė filter between calls, so call it once per control period.
class YawController {
 public:
  /// options must satisfy isValid (checked by assert in debug builds).
  explicit YawController(YawControllerOptions options = {});

  /// The yaw-rate command r, rad/s, for the measured yaw ψ and rate ψ̇ and the reference.
  /// dt_s ≤ 0 or non-finite holds the filter; a non-finite ψ, ψ̇, ψ_ref or ψ̇_ref gives 0
  /// (hold the heading) and leaves the filter untouched.
  double update(double yaw_rad, double yaw_rate_rad_s, double yaw_ref_rad, double yaw_rate_ref_rad_s, double dt_s);

  /// Forgets the filter: the next update starts it at that update's ė.
  void reset();

  /// The gains and limits in use.
  const YawControllerOptions& options() const { return options_; }

 private:
  YawControllerOptions options_;
  double rate_error_filtered_rad_s_ = 0.0;
  bool has_filtered_ = false;
};

/// The heading from p_from_world to p_to_world, atan2 of the horizontal offset; fallback_yaw_rad
/// when that offset is shorter than min_distance_m (right above the target the direction is
/// ill-defined) or an input is non-finite.
double yawTowards(const Eigen::Vector3d& p_from_world, const Eigen::Vector3d& p_to_world, double fallback_yaw_rad,
                  double min_distance_m);

/// ψ̇, the time derivative of common::yawOf(q_world_body) at the body rate omega_body; at
/// ±90° pitch, where the Z-Y-X yaw is undefined, the world z component of the rate.
double yawRateOf(const Eigen::Quaterniond& q_world_body, const Eigen::Vector3d& omega_body);

}  // namespace quadtrack::control
