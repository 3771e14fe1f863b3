#include "sim/excitation_trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "common/angles.hpp"
#include "common/rotation.hpp"
#include "common/validation.hpp"

namespace quadtrack::sim {
namespace {

using common::isPositiveFinite;
using common::reportInvalid;

// Maxima of |S'| and |S''| on [0, 1]. S' = 630 w⁴ with w = u(1 − u) ≤ 1/4 gives 630/256 at
// u = ½; S'' = 2520 w³ (1 − 2u) = 2520 w³ √(1 − 4w) peaks where 3(1 − 4w) = 2w, w = 3/14.
constexpr double kRampSlopeMax = 630.0 / 256.0;
const double kRampCurvatureMax = 2520.0 * (27.0 / 2744.0) / std::sqrt(7.0);

// Per axis (x, y, z, yaw): frequency ratios of the two sinusoids (incommensurate, so the
// pattern never closes), their share of the amplitude, and phases that decorrelate the axes.
constexpr std::array<std::array<double, 2>, 4> kFrequencyRatios{{{1.0, 2.17}, {1.31, 2.71}, {0.87, 1.93}, {0.71, 1.59}}};
constexpr std::array<double, 2> kAmplitudeShare{0.6, 0.4};
constexpr std::array<std::array<double, 2>, 4> kPhases_rad{{{0.0, 1.1}, {2.3, 0.4}, {1.7, 2.9}, {0.9, 2.2}}};

// Polynomial coefficients of S(u), by power of u.
constexpr std::array<double, 10> kRampCoefficients{0.0, 0.0, 0.0, 0.0, 0.0, 126.0, -420.0, 540.0, -315.0, 70.0};

// Guards of flatnessToAttitude: a thrust vector shorter than this (m/s²) is free fall, a
// heading cross product shorter than this has no defined body x axis.
constexpr double kMinThrustAcceleration_m_s2 = 1e-6;
constexpr double kMinHeadingCross = 1e-9;

double binomial(int n, int k) {
  double c = 1.0;
  for (int i = 1; i <= k; ++i) c = c * (n - k + i) / i;
  return c;
}

// A unit vector n = u/|u| and its first two time derivatives, from those of u:
// u = n s gives u̇ = ṅ s + n ṡ and ü = n̈ s + 2 ṅ ṡ + n s̈, with ṡ = n·u̇, s̈ = ṅ·u̇ + n·ü.
struct UnitDerivatives {
  Eigen::Vector3d n, n_dot, n_ddot;
};
UnitDerivatives normalizeWithDerivatives(const Eigen::Vector3d& u, const Eigen::Vector3d& u_dot,
                                         const Eigen::Vector3d& u_ddot) {
  const double s = u.norm();
  UnitDerivatives d;
  d.n = u / s;
  const double s_dot = d.n.dot(u_dot);
  d.n_dot = (u_dot - d.n * s_dot) / s;
  const double s_ddot = d.n_dot.dot(u_dot) + d.n.dot(u_ddot);
  d.n_ddot = (u_ddot - 2.0 * d.n_dot * s_dot - d.n * s_ddot) / s;
  return d;
}

// The largest frequency scale s (rad/s, multiplying the ratios) whose Leibniz bounds on the
// axis' first two derivatives stay within the limits, capped at a_max/v_max, the frequency at
// which one sinusoid meets both limits together.
double frequencyScale(double amplitude, const std::array<double, 2>& ratios, double ramp_s, double v_max,
                      double a_max) {
  double sum_ar = 0.0;
  double sum_ar2 = 0.0;
  for (int k = 0; k < 2; ++k) {
    sum_ar += kAmplitudeShare[k] * amplitude * ratios[k];
    sum_ar2 += kAmplitudeShare[k] * amplitude * ratios[k] * ratios[k];
  }
  const double cap = a_max / v_max;
  if (sum_ar <= 0.0) return cap;
  // v: S'max A/T + s Σar ≤ v_max.
  const double s_v = (v_max - kRampSlopeMax * amplitude / ramp_s) / sum_ar;
  // a: S''max A/T² + 2 S'max/T · s Σar + s² Σar² ≤ a_max, the positive root of q s² + 2b s − c.
  const double b = kRampSlopeMax / ramp_s * sum_ar;
  const double c = a_max - kRampCurvatureMax * amplitude / (ramp_s * ramp_s);
  const double s_a = c / (b + std::sqrt(b * b + sum_ar2 * c));
  return std::min({s_v, s_a, cap});
}

// One axis: the amplitude is the smallest of the half-width, the largest the ramp alone
// keeps within half of each limit, and v_max²/a_max (one sinusoid meeting both limits).
ExcitationAxis makeAxis(int j, double center, double half_width, double ramp_s, double v_max, double a_max) {
  const double amplitude = std::min({half_width, v_max * ramp_s / (2.0 * kRampSlopeMax),
                                     a_max * ramp_s * ramp_s / (2.0 * kRampCurvatureMax), v_max * v_max / a_max});
  const double scale = frequencyScale(amplitude, kFrequencyRatios[j], ramp_s, v_max, a_max);
  ExcitationAxis axis;
  axis.center = center;
  for (int k = 0; k < 2; ++k) {
    axis.amplitude[k] = kAmplitudeShare[k] * amplitude;
    axis.angular_frequency_rad_s[k] = scale * kFrequencyRatios[j][k];
    axis.phase_rad[k] = kPhases_rad[j][k];
  }
  return axis;
}

// Body x = normalise(y_c × z_b) with y_c the horizontal left of the heading, and its first
// two derivatives; x_b ⟂ y_c puts x_b in the vertical plane of the heading, so the Z-Y-X
// yaw of the attitude is exactly ψ. Nullopt when z_b is along y_c (x_b undefined).
std::optional<UnitDerivatives> bodyXAxis(const UnitDerivatives& z, double yaw_rad, double yaw_rate_rad_s,
                                         double yaw_acceleration_rad_s2) {
  const Eigen::Vector3d x_c(std::cos(yaw_rad), std::sin(yaw_rad), 0.0);
  const Eigen::Vector3d y_c(-x_c.y(), x_c.x(), 0.0);
  const double r = yaw_rate_rad_s;
  const Eigen::Vector3d y_c_dot = -r * x_c;
  const Eigen::Vector3d y_c_ddot = -yaw_acceleration_rad_s2 * x_c - r * r * y_c;
  const Eigen::Vector3d u = y_c.cross(z.n);
  if (!(u.norm() > kMinHeadingCross)) return std::nullopt;
  const Eigen::Vector3d u_dot = y_c_dot.cross(z.n) + y_c.cross(z.n_dot);
  const Eigen::Vector3d u_ddot = y_c_ddot.cross(z.n) + 2.0 * y_c_dot.cross(z.n_dot) + y_c.cross(z.n_ddot);
  return normalizeWithDerivatives(u, u_dot, u_ddot);
}

}  // namespace

FlatAttitude flatnessToAttitude(const FlatOutput& flat, double mass_kg, double gravity_m_s2) {
  FlatAttitude out;
  out.kinematics.q_world_body = common::yawQuaternion(flat.yaw_rad);
  // Thrust direction: t = a − g_world = a + g e_z, and its derivatives jerk and snap.
  const Eigen::Vector3d t = flat.a_world + Eigen::Vector3d(0.0, 0.0, gravity_m_s2);
  if (!(t.norm() > kMinThrustAcceleration_m_s2)) return out;
  const UnitDerivatives z = normalizeWithDerivatives(t, flat.jerk_world, flat.snap_world);
  const std::optional<UnitDerivatives> x = bodyXAxis(z, flat.yaw_rad, flat.yaw_rate_rad_s, flat.yaw_acceleration_rad_s2);
  if (!x) return out;
  // y_b = z_b × x_b and its derivatives by the product rule.
  const Eigen::Vector3d y = z.n.cross(x->n);
  const Eigen::Vector3d y_dot = z.n_dot.cross(x->n) + z.n.cross(x->n_dot);
  const Eigen::Vector3d y_ddot = z.n_ddot.cross(x->n) + 2.0 * z.n_dot.cross(x->n_dot) + z.n.cross(x->n_ddot);
  Eigen::Matrix3d R, R_dot, R_ddot;
  R << x->n, y, z.n;
  R_dot << x->n_dot, y_dot, z.n_dot;
  R_ddot << x->n_ddot, y_ddot, z.n_ddot;
  // Rᵀ Ṙ = [ω]×; its derivative Rᵀ R̈ + ṘᵀṘ = [α]×, where ṘᵀṘ = −[ω]×² is symmetric, so
  // the skew part of Rᵀ R̈ is [α]×.
  out.ok = true;
  out.thrust_n = mass_kg * t.norm();
  out.kinematics.q_world_body = Eigen::Quaterniond(R).normalized();
  out.kinematics.omega_body = common::vee(R.transpose() * R_dot);
  out.kinematics.alpha_body = common::vee(R.transpose() * R_ddot);
  out.kinematics.specific_force_body = R.transpose() * t;
  return out;
}

bool ExcitationOptions::isValid(std::string* error) const {
  if (!bounds_world.isValid()) return reportInvalid(error, "bounds_world must be finite with min <= max");
  if (!std::isfinite(margin_m) || margin_m < 0.0) return reportInvalid(error, "margin_m must be finite and >= 0");
  if ((bounds_world.size().array() <= 2.0 * margin_m).any())
    return reportInvalid(error, "margin_m leaves no room inside bounds_world on some axis");
  if (!isPositiveFinite(ramp_duration_s)) return reportInvalid(error, "ramp_duration_s must be finite and > 0");
  if (!isPositiveFinite(max_speed_m_s)) return reportInvalid(error, "max_speed_m_s must be finite and > 0");
  if (!isPositiveFinite(max_acceleration_m_s2))
    return reportInvalid(error, "max_acceleration_m_s2 must be finite and > 0");
  if (!std::isfinite(initial_yaw_rad)) return reportInvalid(error, "initial_yaw_rad must be finite");
  if (!std::isfinite(yaw_amplitude_rad) || yaw_amplitude_rad < 0.0)
    return reportInvalid(error, "yaw_amplitude_rad must be finite and >= 0");
  if (!isPositiveFinite(max_yaw_rate_rad_s)) return reportInvalid(error, "max_yaw_rate_rad_s must be finite and > 0");
  if (!isPositiveFinite(max_yaw_acceleration_rad_s2))
    return reportInvalid(error, "max_yaw_acceleration_rad_s2 must be finite and > 0");
  return true;
}

double smoothRamp(double u, int order) {
  if (order < 0 || order > 9) return 0.0;
  if (u <= 0.0) return 0.0;
  if (u >= 1.0) return order == 0 ? 1.0 : 0.0;
  // Horner on the order-th derivative: Σ_k c_k k!/(k − order)! u^(k − order).
  double value = 0.0;
  for (int k = 9; k >= order; --k) {
    double falling = 1.0;
    for (int i = 0; i < order; ++i) falling *= k - i;
    value = value * u + kRampCoefficients[k] * falling;
  }
  return value;
}

std::optional<ExcitationTrajectory> ExcitationTrajectory::create(const ExcitationOptions& options,
                                                                 std::string* error) {
  if (!options.isValid(error)) return std::nullopt;
  ExcitationTrajectory trajectory;
  const Eigen::Vector3d margin = Eigen::Vector3d::Constant(options.margin_m);
  trajectory.flight_box_ = {options.bounds_world.min + margin, options.bounds_world.max - margin};
  trajectory.ramp_duration_s_ = options.ramp_duration_s;
  const Eigen::Vector3d center = trajectory.flight_box_.center();
  const Eigen::Vector3d half = 0.5 * trajectory.flight_box_.size();
  for (int j = 0; j < 3; ++j) {
    trajectory.axes_[j] = makeAxis(j, center(j), half(j), options.ramp_duration_s, options.max_speed_m_s,
                                   options.max_acceleration_m_s2);
  }
  trajectory.axes_[3] = makeAxis(3, options.initial_yaw_rad, options.yaw_amplitude_rad, options.ramp_duration_s,
                                 options.max_yaw_rate_rad_s, options.max_yaw_acceleration_rad_s2);
  return trajectory;
}

double ExcitationTrajectory::axisDerivative(int j, int order, double t_s) const {
  const ExcitationAxis& axis = axes_[j];
  const double offset = order == 0 ? axis.center : 0.0;
  if (!(t_s > 0.0)) return offset;  // at rest before the start (S and its derivatives vanish)
  // Leibniz: (ρ σ)^(n) = Σ_k C(n, k) ρ^(k) σ^(n − k), ρ(t) = S(t/T), σ = Σ a sin(ω t + φ).
  const double u = t_s / ramp_duration_s_;
  double value = 0.0;
  double ramp_scale = 1.0;  // 1/T^k
  for (int k = 0; k <= order; ++k) {
    const double rho_k = smoothRamp(u, k) * ramp_scale;
    ramp_scale /= ramp_duration_s_;
    if (rho_k == 0.0) continue;
    const int m = order - k;
    double sigma_m = 0.0;
    for (int h = 0; h < 2; ++h) {
      // d^m/dt^m sin(ω t + φ) = ω^m sin(ω t + φ + m π/2).
      const double w = axis.angular_frequency_rad_s[h];
      sigma_m += axis.amplitude[h] * std::pow(w, m) * std::sin(w * t_s + axis.phase_rad[h] + 0.5 * m * std::numbers::pi);
    }
    value += binomial(order, k) * rho_k * sigma_m;
  }
  return offset + value;
}

FlatOutput ExcitationTrajectory::evaluate(double t_s) const {
  FlatOutput out;
  for (int j = 0; j < 3; ++j) {
    out.p_world(j) = axisDerivative(j, 0, t_s);
    out.v_world(j) = axisDerivative(j, 1, t_s);
    out.a_world(j) = axisDerivative(j, 2, t_s);
    out.jerk_world(j) = axisDerivative(j, 3, t_s);
    out.snap_world(j) = axisDerivative(j, 4, t_s);
  }
  out.yaw_rad = common::wrapAngle(axisDerivative(3, 0, t_s));
  out.yaw_rate_rad_s = axisDerivative(3, 1, t_s);
  out.yaw_acceleration_rad_s2 = axisDerivative(3, 2, t_s);
  return out;
}

}  // namespace quadtrack::sim
