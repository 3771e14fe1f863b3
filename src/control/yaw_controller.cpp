#include "control/yaw_controller.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>
#include <utility>

#include "common/angles.hpp"
#include "common/validation.hpp"

namespace quadtrack::control {

using common::reportInvalid;

bool YawControllerOptions::isValid(std::string* error) const {
  if (!common::isNonNegativeFinite(proportional_gain_1_s))
    return reportInvalid(error, "proportional_gain_1_s must be finite and >= 0");
  if (!common::isNonNegativeFinite(derivative_gain)) {
    return reportInvalid(error, "derivative_gain must be finite and >= 0");
  }
  if (!common::isPositiveFinite(max_yaw_rate_rad_s)) {
    return reportInvalid(error, "max_yaw_rate_rad_s must be finite and > 0");
  }
  if (!common::isPositiveFinite(derivative_cutoff_hz))
    return reportInvalid(error, "derivative_cutoff_hz must be finite and > 0");
  return true;
}

YawController::YawController(YawControllerOptions options) : options_(std::move(options)) {
  assert(options_.isValid(nullptr));
}

void YawController::reset() {
  rate_error_filtered_rad_s_ = 0.0;
  has_filtered_ = false;
}

double YawController::update(double yaw_rad, double yaw_rate_rad_s, double yaw_ref_rad, double yaw_rate_ref_rad_s,
                             double dt_s) {
  if (!std::isfinite(yaw_rad) || !std::isfinite(yaw_rate_rad_s) || !std::isfinite(yaw_ref_rad) ||
      !std::isfinite(yaw_rate_ref_rad_s)) {
    return 0.0;
  }
  const double error_rad = common::angleDifference(yaw_ref_rad, yaw_rad);
  const double rate_error_rad_s = yaw_rate_ref_rad_s - yaw_rate_rad_s;
  if (!has_filtered_) {
    rate_error_filtered_rad_s_ = rate_error_rad_s;
    has_filtered_ = true;
  } else if (std::isfinite(dt_s) && dt_s > 0.0) {
    // Discrete first-order low-pass: β = dt/(dt + 1/(2π f_c)).
    const double time_constant_s = 1.0 / (2.0 * std::numbers::pi * options_.derivative_cutoff_hz);
    rate_error_filtered_rad_s_ += dt_s / (dt_s + time_constant_s) * (rate_error_rad_s - rate_error_filtered_rad_s_);
  }
  const double command_rad_s = yaw_rate_ref_rad_s + options_.proportional_gain_1_s * error_rad +
                               options_.derivative_gain * rate_error_filtered_rad_s_;
  return std::clamp(command_rad_s, -options_.max_yaw_rate_rad_s, options_.max_yaw_rate_rad_s);
}

double yawTowards(const Eigen::Vector3d& p_from_world, const Eigen::Vector3d& p_to_world, double fallback_yaw_rad,
                  double min_distance_m) {
  const Eigen::Vector2d offset = (p_to_world - p_from_world).head<2>();
  // Written so that a NaN offset or min_distance_m takes the fallback.
  if (!(offset.allFinite() && offset.norm() >= min_distance_m)) return fallback_yaw_rad;
  return std::atan2(offset.y(), offset.x());
}

double yawRateOf(const Eigen::Quaterniond& q_world_body, const Eigen::Vector3d& omega_body) {
  const Eigen::Matrix3d R = q_world_body.normalized().toRotationMatrix();
  // ψ = atan2(R₁₀, R₀₀) and Ṙ = R [ω]×, whose first column is R (ω × e_x) = R (0, ω_z, −ω_y).
  const double r00_dot = R(0, 1) * omega_body.z() - R(0, 2) * omega_body.y();
  const double r10_dot = R(1, 1) * omega_body.z() - R(1, 2) * omega_body.y();
  const double cos2_pitch = R(0, 0) * R(0, 0) + R(1, 0) * R(1, 0);
  if (cos2_pitch < 1e-12) return (R * omega_body).z();  // within 1e-6 rad of ±90° pitch
  return (R(0, 0) * r10_dot - R(1, 0) * r00_dot) / cos2_pitch;
}

}  // namespace quadtrack::control
