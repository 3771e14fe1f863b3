#pragma once
// The target's motion model of eq. (1)-(2): constant turn rate and velocity (CTRV) in the
// world ENU plane, with state x = [px, py, v, θ, θ̇] (m, m, m/s, rad, rad/s); θ is the
// heading from the world x axis, v the signed speed along it. The exact flow, its analytic
// Jacobian, and the process noise of white longitudinal and yaw accelerations (the w(t) of
// eq. (1)). A constant-velocity variant (θ̇ taken as 0) serves as a baseline predictor.

#include <string>

#include <Eigen/Core>

namespace quadtrack::target {

/// CTRV state [px, py, v, θ, θ̇] in world ENU (m, m, m/s, rad, rad/s), θ in (-π, π].
using CtrvState = Eigen::Matrix<double, 5, 1>;
/// A 5×5 matrix over CtrvState (covariance, Jacobian, process noise).
using CtrvMatrix = Eigen::Matrix<double, 5, 5>;

/// Indices of the CtrvState components.
namespace ctrv {
inline constexpr Eigen::Index kPx = 0;        ///< world x, m
inline constexpr Eigen::Index kPy = 1;        ///< world y, m
inline constexpr Eigen::Index kV = 2;         ///< speed along the heading, m/s
inline constexpr Eigen::Index kTheta = 3;     ///< heading from the world x axis, rad
inline constexpr Eigen::Index kThetaDot = 4;  ///< turn rate, rad/s
}  // namespace ctrv

/// Power spectral densities of the white noises driving v̇ and θ̈ (the w(t) of eq. (1)).
struct CtrvNoise {
  double q_a = 0.05;      ///< longitudinal acceleration, m²/s³ (Var[Δv] = q_a·Δt)
  double q_alpha = 0.1;   ///< yaw acceleration, rad²/s⁵ (Var[Δθ̇] = q_alpha·Δt)

  /// False, with a message naming the field, unless both densities are finite and ≥ 0.
  bool isValid(std::string* error) const;
};

/// Motion model used to propagate a state.
enum class MotionModel {
  kCtrv,              ///< eq. (2): constant speed and turn rate
  kConstantVelocity,  ///< straight line at constant speed (the turn rate's mean taken as 0)
};

/// Stable lower-case name of a model ("ctrv", "constant_velocity").
const char* toString(MotionModel model);

/// The exact solution of eq. (2) after dt_s seconds (any sign of θ̇, including 0); θ wrapped.
CtrvState propagateCtrv(const CtrvState& x, double dt_s);

/// F = ∂propagateCtrv(x, dt_s)/∂x, analytic and smooth through θ̇ = 0.
CtrvMatrix ctrvJacobian(const CtrvState& x, double dt_s);

/// Covariance added over dt_s by the white accelerations of `noise`: ∫₀^dt Φ G Q_c Gᵀ Φᵀ ds
/// along the CTRV flow from x (see the .cpp for the quadrature and its accuracy).
CtrvMatrix ctrvProcessNoise(const CtrvState& x, double dt_s, const CtrvNoise& noise);

/// Straight-line motion at speed v and heading θ for dt_s seconds; θ̇ is carried unchanged.
CtrvState propagateConstantVelocity(const CtrvState& x, double dt_s);

/// The CTRV Jacobian at θ̇ = 0: the turn rate's uncertainty, not its mean, still spreads
/// the heading and the position, so the predicted covariance stays honest.
CtrvMatrix constantVelocityJacobian(const CtrvState& x, double dt_s);

/// The CTRV process noise at θ̇ = 0.
CtrvMatrix constantVelocityProcessNoise(const CtrvState& x, double dt_s, const CtrvNoise& noise);

/// [sin(a)/a, d/da sin(a)/a], accurate through a = 0 (Taylor series for small |a|).
Eigen::Vector2d sincAndDerivative(double a);

/// Propagates mean x and covariance P (P ← F P Fᵀ + Q, symmetrised) over dt_s ≥ 0 in
/// sub-steps of at most max_step_s (at most 10000 of them: longer gaps use longer steps;
/// max_step_s ≤ 0 means one step).
void propagateMeanAndCovariance(MotionModel model, const CtrvNoise& noise, double dt_s, double max_step_s,
                                CtrvState& x, CtrvMatrix& P);

}  // namespace quadtrack::target
