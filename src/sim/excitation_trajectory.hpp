#pragma once
// A smooth excitation flight for visual-inertial datasets: on each of x, y, z and yaw a sum
// of two sinusoids of incommensurate frequencies (so the motion never repeats and excites
// every axis), multiplied by a C⁴ start ramp so the vehicle leaves hover at rest:
//   x_j(t) = c_j + S(t/T) · Σ_k a_jk sin(ω_jk t + φ_jk),
// S the 9th-order smoothstep (value 0 → 1, first four derivatives zero at both ends).
// Position, velocity, acceleration, jerk and snap are analytic (Leibniz' rule), and so are
// yaw and its first two derivatives; flatnessToAttitude turns them into the attitude, body
// rate, angular acceleration and specific force of a drag-free quadrotor flying it.
//
// Bounds: |S| ≤ 1 and |Σ a sin| ≤ Σ|a| = A_j ≤ half the flight box, so the position never
// leaves the box. Per-axis speed and acceleration stay below the limits at all times,
// ramp included, because the frequency scale is chosen from the Leibniz bound
//   |x'|  ≤ S'max/T · A + Σ a ω,   |x''| ≤ S''max/T² · A + 2 S'max/T · Σ a ω + Σ a ω².

#include <array>
#include <optional>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "common/axis_box.hpp"
#include "sim/body_kinematics.hpp"

namespace quadtrack::sim {

/// Where and how hard the excitation flight may go.
struct ExcitationOptions {
  /// The room, m; the trajectory stays inside it shrunk by margin_m on every side.
  common::AxisBox bounds_world{Eigen::Vector3d(-2.0, -2.0, 0.0), Eigen::Vector3d(2.0, 2.0, 2.5)};
  double margin_m = 0.5;
  /// Length of the start ramp, s; longer ramps allow larger amplitudes.
  double ramp_duration_s = 5.0;
  double max_speed_m_s = 1.5;          ///< per axis
  double max_acceleration_m_s2 = 3.0;  ///< per axis (≈ 17° of tilt)
  double initial_yaw_rad = 0.0;        ///< yaw at the start and centre of its oscillation
  double yaw_amplitude_rad = 0.8;      ///< upper bound on the yaw excursion
  double max_yaw_rate_rad_s = 1.0;
  double max_yaw_acceleration_rad_s2 = 2.0;

  /// False, with a message naming the field, for an invalid box, a margin that leaves no
  /// room, or a non-positive, non-finite duration or limit.
  bool isValid(std::string* error) const;
};

/// One axis of the trajectory: centre plus ramped sum of two sinusoids (m or rad).
struct ExcitationAxis {
  double center = 0.0;
  std::array<double, 2> amplitude{};
  std::array<double, 2> angular_frequency_rad_s{};
  std::array<double, 2> phase_rad{};
};

/// The flat outputs of a quadrotor and their derivatives at one time, world ENU.
struct FlatOutput {
  Eigen::Vector3d p_world = Eigen::Vector3d::Zero();     ///< m
  Eigen::Vector3d v_world = Eigen::Vector3d::Zero();     ///< m/s
  Eigen::Vector3d a_world = Eigen::Vector3d::Zero();     ///< m/s²
  Eigen::Vector3d jerk_world = Eigen::Vector3d::Zero();  ///< m/s³
  Eigen::Vector3d snap_world = Eigen::Vector3d::Zero();  ///< m/s⁴
  double yaw_rad = 0.0;
  double yaw_rate_rad_s = 0.0;
  double yaw_acceleration_rad_s2 = 0.0;
};

/// The vehicle motion that realises a FlatOutput.
struct FlatAttitude {
  bool ok = false;  ///< false when the thrust vanishes or body z is horizontal along the heading
  double thrust_n = 0.0;  ///< collective thrust m·|a − g|
  BodyKinematics kinematics;
};

/// The 9th-order smoothstep S(u) = ∫₀ᵘ 630 s⁴(1 − s)⁴ ds = 126u⁵ − 420u⁶ + 540u⁷ − 315u⁸ + 70u⁹
/// and its derivatives, order 0-9; 0 before u = 0 and 1 (derivatives 0) after u = 1.
double smoothRamp(double u, int order);

/// Attitude, rates and specific force of a drag-free quadrotor of mass_kg following flat,
/// by differential flatness: body z along a − g, body x in the vertical plane of the yaw
/// heading (so yawOf(q) = yaw), ω and α from the first two derivatives of that construction.
/// When !ok the attitude is the yaw alone, rates and thrust zero.
FlatAttitude flatnessToAttitude(const FlatOutput& flat, double mass_kg, double gravity_m_s2);

/// The excitation flight; starts at rest at the centre of the flight box at t = 0.
class ExcitationTrajectory {
 public:
  /// Builds the trajectory, or nullopt with the message of options.isValid.
  static std::optional<ExcitationTrajectory> create(const ExcitationOptions& options, std::string* error);

  /// Flat outputs at t_s (before 0: at rest at the start).
  FlatOutput evaluate(double t_s) const;

  /// The box the position stays in (bounds shrunk by the margin).
  const common::AxisBox& flightBox() const { return flight_box_; }
  /// The four axes, x y z yaw.
  const std::array<ExcitationAxis, 4>& axes() const { return axes_; }
  /// Length of the start ramp, s.
  double rampDuration_s() const { return ramp_duration_s_; }

 private:
  ExcitationTrajectory() = default;

  /// The order-th time derivative (0-4) of axis j at t_s.
  double axisDerivative(int j, int order, double t_s) const;

  common::AxisBox flight_box_;
  std::array<ExcitationAxis, 4> axes_{};
  double ramp_duration_s_ = 1.0;
};

}  // namespace quadtrack::sim
