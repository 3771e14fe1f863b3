#include "sim/attitude_controller.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <numbers>

#include "common/rotation.hpp"
#include "common/validation.hpp"

namespace quadtrack::sim {
namespace {

using common::reportInvalid;

bool isNonNegative(const Eigen::Vector3d& v) { return v.allFinite() && (v.array() >= 0.0).all(); }
bool isPositive(const Eigen::Vector3d& v) { return v.allFinite() && (v.array() > 0.0).all(); }
double finiteOrZero(double x) { return std::isfinite(x) ? x : 0.0; }
Eigen::Vector3d finiteOrZero(const Eigen::Vector3d& v) { return v.allFinite() ? v : Eigen::Vector3d::Zero(); }

// Largest interval [lo, hi] ∋ 0 of scalars s with f + s·u inside [f_min, f_max] on every
// rotor, for f already inside the bounds.
void feasibleScaleInterval(const Eigen::Vector4d& f, const Eigen::Vector4d& u, double f_min, double f_max, double& lo,
                           double& hi) {
  lo = -std::numeric_limits<double>::infinity();
  hi = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 4; ++i) {
    if (u(i) > 0.0) {
      hi = std::min(hi, (f_max - f(i)) / u(i));
      lo = std::max(lo, (f_min - f(i)) / u(i));
    } else if (u(i) < 0.0) {
      hi = std::min(hi, (f_min - f(i)) / u(i));
      lo = std::max(lo, (f_max - f(i)) / u(i));
    }
  }
  // f inside the bounds puts 0 in the interval up to rounding; keep it there exactly.
  lo = std::min(lo, 0.0);
  hi = std::max(hi, 0.0);
}

// Scales u in place so that max(u) − min(u) ≤ range; returns the scale applied (≤ 1).
double fitSpread(double range, Eigen::Vector4d& u) {
  const double spread = u.maxCoeff() - u.minCoeff();
  if (spread <= range) return 1.0;
  const double scale = range / spread;
  u *= scale;
  return scale;
}

// The collective thrust nearest `thrust` for which per_rotor·thrust + u lies inside
// [f_min, f_max] on every rotor; u's spread must already fit the range.
double shiftIntoRange(double thrust, double per_rotor, const Eigen::Vector4d& u, double f_min, double f_max) {
  const Eigen::Vector4d f = Eigen::Vector4d::Constant(per_rotor * thrust) + u;
  if (f.minCoeff() < f_min) return thrust + (f_min - f.minCoeff()) / per_rotor;
  if (f.maxCoeff() > f_max) return thrust + (f_max - f.maxCoeff()) / per_rotor;
  return thrust;
}

}  // namespace

bool AttitudeControllerOptions::isValid(std::string* error) const {
  if (!isNonNegative(attitude_gain_1_s)) return reportInvalid(error, "attitude_gain_1_s must be finite and >= 0");
  if (!isNonNegative(rate_p_gain_1_s)) return reportInvalid(error, "rate_p_gain_1_s must be finite and >= 0");
  if (!isNonNegative(rate_i_gain_1_s2)) return reportInvalid(error, "rate_i_gain_1_s2 must be finite and >= 0");
  if (!isNonNegative(rate_d_gain)) return reportInvalid(error, "rate_d_gain must be finite and >= 0");
  if (!isPositive(max_rate_rad_s)) return reportInvalid(error, "max_rate_rad_s must be finite and > 0");
  if (!isNonNegative(integral_limit_rad_s2))
    return reportInvalid(error, "integral_limit_rad_s2 must be finite and >= 0");
  if (!std::isfinite(derivative_cutoff_hz) || derivative_cutoff_hz <= 0.0)
    return reportInvalid(error, "derivative_cutoff_hz must be finite and > 0");
  return true;
}

QuadrotorMixer::QuadrotorMixer(const QuadrotorParameters& parameters)
    : parameters_(parameters),
      allocation_(allocationMatrix(parameters)),
      allocation_inverse_(allocation_.inverse()) {
  // allocate() relies on the X configuration's uniform thrust column.
  assert((allocation_inverse_.col(0).array() - 0.25).abs().maxCoeff() < 1e-12);
  const double k_f = parameters.thrust_coefficient;
  min_rotor_thrust_n_ = k_f * parameters.min_rotor_speed_rad_s * parameters.min_rotor_speed_rad_s;
  max_rotor_thrust_n_ = k_f * parameters.max_rotor_speed_rad_s * parameters.max_rotor_speed_rad_s;
}

MixerOutput QuadrotorMixer::allocate(double thrust_n, const Eigen::Vector3d& torque_body_nm) const {
  const double f_min = min_rotor_thrust_n_;
  const double f_max = max_rotor_thrust_n_;
  const Eigen::Vector3d torque_demand = finiteOrZero(torque_body_nm);
  const double thrust_demand = finiteOrZero(thrust_n);

  // 1. Collective thrust within what four rotors can give.
  double thrust = std::clamp(thrust_demand, 4.0 * f_min, 4.0 * f_max);
  // 2. Roll/pitch first: scaled (direction kept) until its spread fits the rotor range.
  Eigen::Vector4d u_rp = allocation_inverse_.col(1) * torque_demand.x() + allocation_inverse_.col(2) * torque_demand.y();
  const double rp_scale = fitSpread(f_max - f_min, u_rp);
  // 3. Then thrust: shifted as little as possible to bring every rotor into range.
  const double thrust_per_rotor = allocation_inverse_(0, 0);  // 1/4: the X allocation's thrust column
  thrust = shiftIntoRange(thrust, thrust_per_rotor, u_rp, f_min, f_max);
  Eigen::Vector4d f = Eigen::Vector4d::Constant(thrust_per_rotor * thrust) + u_rp;
  // 4. Yaw last: clipped to the headroom left.
  const Eigen::Vector4d u_yaw = allocation_inverse_.col(3);
  double lo = 0.0;
  double hi = 0.0;
  feasibleScaleInterval(f, u_yaw, f_min, f_max, lo, hi);
  const double yaw_torque = std::clamp(torque_demand.z(), lo, hi);
  f += u_yaw * yaw_torque;

  MixerOutput out;
  out.rotor_thrusts_n = f.cwiseMax(f_min).cwiseMin(f_max);  // rounding only
  // √(k_f ω_max² / k_f) can round one ulp past ω_max: clamp again.
  out.rotor_speed_commands = (out.rotor_thrusts_n / parameters_.thrust_coefficient)
                                 .cwiseSqrt()
                                 .cwiseMax(parameters_.min_rotor_speed_rad_s)
                                 .cwiseMin(parameters_.max_rotor_speed_rad_s);
  const Eigen::Vector4d wrench = allocation_ * out.rotor_thrusts_n;
  out.thrust_n = wrench(0);
  out.torque_body_nm = wrench.tail<3>();
  out.saturated = thrust != thrust_demand || rp_scale < 1.0 || yaw_torque != torque_demand.z();
  return out;
}

AttitudeController::AttitudeController(const QuadrotorParameters& parameters, AttitudeControllerOptions options)
    : parameters_(parameters), options_(std::move(options)), mixer_(parameters) {
  assert(options_.isValid(nullptr));
}

void AttitudeController::reset() {
  integral_rad_s2_.setZero();
  omega_dot_filtered_.setZero();
  has_previous_ = false;
}

Eigen::Vector3d AttitudeController::updateRateDerivative(const Eigen::Vector3d& omega_body, double dt_s) {
  if (has_previous_ && dt_s > 0.0) {
    const Eigen::Vector3d raw = (omega_body - previous_omega_body_) / dt_s;
    // Discrete first-order low-pass: β = dt/(dt + 1/(2π f_c)).
    const double time_constant_s = 1.0 / (2.0 * std::numbers::pi * options_.derivative_cutoff_hz);
    const double beta = dt_s / (dt_s + time_constant_s);
    omega_dot_filtered_ += beta * (raw - omega_dot_filtered_);
  }
  previous_omega_body_ = omega_body;
  has_previous_ = true;
  return omega_dot_filtered_;
}

InnerLoopOutput AttitudeController::updateAttitude(const QuadrotorState& state, const AttitudeSetpoint& setpoint,
                                                   double dt_s) {
  const Eigen::Quaterniond q = state.q_world_body.normalized();
  const Eigen::Quaterniond q_sp =
      setpoint.q_world_body_desired.coeffs().allFinite() && setpoint.q_world_body_desired.norm() > 0.0
          ? setpoint.q_world_body_desired.normalized()
          : q;
  // The error rotation in body axes, the short way round (Log picks an angle ≤ π).
  const Eigen::Vector3d attitude_error_body = common::logQuaternion(q.conjugate() * q_sp);
  RateSetpoint rates;
  rates.collective_thrust_n = setpoint.collective_thrust_n;
  rates.omega_body_desired =
      options_.attitude_gain_1_s.cwiseProduct(attitude_error_body) + finiteOrZero(setpoint.omega_body_feedforward);
  return updateRates(state, rates, dt_s);
}

InnerLoopOutput AttitudeController::updateRates(const QuadrotorState& state, const RateSetpoint& setpoint,
                                                double dt_s) {
  const double dt = std::isfinite(dt_s) && dt_s > 0.0 ? dt_s : 0.0;
  InnerLoopOutput out;
  out.omega_body_setpoint = finiteOrZero(setpoint.omega_body_desired)
                                .cwiseMax(-options_.max_rate_rad_s)
                                .cwiseMin(options_.max_rate_rad_s);
  const Eigen::Vector3d& w = state.omega_body;
  const Eigen::Vector3d rate_error = out.omega_body_setpoint - w;
  const Eigen::Vector3d omega_dot = updateRateDerivative(w, dt);
  const Eigen::Vector3d alpha_sp = options_.rate_p_gain_1_s.cwiseProduct(rate_error) + integral_rad_s2_ -
                                   options_.rate_d_gain.cwiseProduct(omega_dot);
  // Exact inverse of Euler's equations, so the gains act on angular acceleration.
  const Eigen::Vector3d& J = parameters_.inertia_diag_kg_m2;
  out.torque_body_demand_nm = J.cwiseProduct(alpha_sp) + w.cross(J.cwiseProduct(w));
  out.mixer = mixer_.allocate(setpoint.collective_thrust_n, out.torque_body_demand_nm);
  // Anti-windup: integrate only while the mixer delivers what is asked.
  if (!out.mixer.saturated) {
    integral_rad_s2_ += options_.rate_i_gain_1_s2.cwiseProduct(rate_error) * dt;
    integral_rad_s2_ = integral_rad_s2_.cwiseMax(-options_.integral_limit_rad_s2).cwiseMin(options_.integral_limit_rad_s2);
  }
  return out;
}

}  // namespace quadtrack::sim
