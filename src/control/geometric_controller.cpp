#include "control/geometric_controller.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>
#include <utility>

#include "common/rotation.hpp"
#include "common/validation.hpp"

namespace quadtrack::control {
namespace {

using common::reportInvalid;

bool isFiniteNonNegative(const Eigen::Vector3d& v) { return v.allFinite() && (v.array() >= 0.0).all(); }

bool isFinite(const VehicleState& s) {
  return s.p_world.allFinite() && s.v_world.allFinite() && s.q_world_body.coeffs().allFinite() &&
         s.q_world_body.norm() > 0.0 && s.omega_body.allFinite();
}

bool isFinite(const FlatReference& r) {
  return r.p_world.allFinite() && r.v_world.allFinite() && r.a_world.allFinite() && r.j_world.allFinite();
}

// R_d with body z along b3 (unit) and Z-Y-X yaw ψ: b1 ⟂ y_c (see the header).
Eigen::Matrix3d desiredAttitude(const Eigen::Vector3d& b3, double yaw_rad) {
  const Eigen::Vector3d y_c(-std::sin(yaw_rad), std::cos(yaw_rad), 0.0);
  const Eigen::Vector3d b1 = y_c.cross(b3).normalized();
  Eigen::Matrix3d R;
  R << b1, b3.cross(b1), b3;
  return R;
}

// The body rate of R_d along the reference (the header's "rates"), in R_d's axes, for the
// force F of magnitude force_n changing at force_rate_world_n_s.
Eigen::Vector3d bodyRateFeedforward(const Eigen::Matrix3d& R_d, const Eigen::Vector3d& force_rate_world_n_s,
                                    double force_n, double yaw_rad, double yaw_rate_rad_s, bool tilt_follows_reference) {
  const Eigen::Vector3d b1 = R_d.col(0);
  const Eigen::Vector3d b2 = R_d.col(1);
  const Eigen::Vector3d b3 = R_d.col(2);
  double p = 0.0;
  double q = 0.0;
  if (tilt_follows_reference) {
    const Eigen::Vector3d h = (force_rate_world_n_s - b3.dot(force_rate_world_n_s) * b3) / force_n;
    p = -h.dot(b2);
    q = h.dot(b1);
  }
  const Eigen::Vector3d x_c(std::cos(yaw_rad), std::sin(yaw_rad), 0.0);
  const Eigen::Vector3d y_c(-x_c.y(), x_c.x(), 0.0);
  const double r = (yaw_rate_rad_s * b1.dot(x_c) + q * b3.dot(y_c)) / b2.dot(y_c);
  return Eigen::Vector3d(p, q, r);
}

}  // namespace

bool GeometricControllerOptions::isValid(std::string* error) const {
  if (!std::isfinite(mass_kg) || mass_kg <= 0.0) return reportInvalid(error, "mass_kg must be finite and > 0");
  if (!std::isfinite(gravity_m_s2) || gravity_m_s2 <= 0.0)
    return reportInvalid(error, "gravity_m_s2 must be finite and > 0");
  if (!isFiniteNonNegative(position_gain_1_s2))
    return reportInvalid(error, "position_gain_1_s2 must be finite and >= 0");
  if (!isFiniteNonNegative(velocity_gain_1_s)) return reportInvalid(error, "velocity_gain_1_s must be finite and >= 0");
  if (!isFiniteNonNegative(rotor_drag_n_s_m)) return reportInvalid(error, "rotor_drag_n_s_m must be finite and >= 0");
  if (!(max_tilt_rad > 0.0 && max_tilt_rad < 0.5 * std::numbers::pi))
    return reportInvalid(error, "max_tilt_rad must be in (0, pi/2)");
  const double hover_n = mass_kg * gravity_m_s2;
  if (!(min_thrust_n > 0.0 && min_thrust_n < hover_n))
    return reportInvalid(error, "min_thrust_n must be > 0 and below the weight mass_kg * gravity_m_s2");
  if (!(std::isfinite(max_thrust_n) && max_thrust_n > hover_n))
    return reportInvalid(error, "max_thrust_n must be finite and above the weight mass_kg * gravity_m_s2");
  return true;
}

GeometricController::GeometricController(GeometricControllerOptions options) : options_(std::move(options)) {
  assert(options_.isValid(nullptr));
}

GeometricController::LimitedForce GeometricController::limitForce(const Eigen::Vector3d& force_world_n) const {
  const double t_min = options_.min_thrust_n;
  const double t_max = options_.max_thrust_n;
  LimitedForce out;
  out.force_world_n = force_world_n;
  double& f_z = out.force_world_n.z();
  f_z = std::clamp(f_z, t_min, t_max);
  out.thrust_limited = f_z != force_world_n.z();
  const double tilt_bound_n = f_z * std::tan(options_.max_tilt_rad);
  const double thrust_bound_n = std::sqrt(std::max(t_max * t_max - f_z * f_z, 0.0));
  const double horizontal_n = force_world_n.head<2>().norm();
  const double bound_n = std::min(tilt_bound_n, thrust_bound_n);
  if (horizontal_n > bound_n) {
    out.force_world_n.head<2>() *= bound_n / horizontal_n;
    if (tilt_bound_n <= thrust_bound_n) {
      out.tilt_limited = true;
    } else {
      out.thrust_limited = true;
    }
  }
  return out;
}

ControlCommand GeometricController::safeHover(const VehicleState& state) const {
  const bool heading_known = state.q_world_body.coeffs().allFinite() && state.q_world_body.norm() > 0.0;
  ControlCommand command;
  command.collective_thrust_n = options_.mass_kg * options_.gravity_m_s2;
  command.q_world_body_desired =
      common::yawQuaternion(heading_known ? common::yawOf(state.q_world_body.normalized()) : 0.0);
  return command;
}

ControlCommand GeometricController::update(const VehicleState& state, const FlatReference& reference, double yaw_rad,
                                           double yaw_rate_rad_s) const {
  if (!isFinite(state) || !isFinite(reference) || !std::isfinite(yaw_rad) || !std::isfinite(yaw_rate_rad_s)) {
    return safeHover(state);
  }
  const GeometricControllerOptions& o = options_;
  const Eigen::Matrix3d R = state.q_world_body.normalized().toRotationMatrix();
  const Eigen::Vector3d e_p = reference.p_world - state.p_world;
  const Eigen::Vector3d e_v = reference.v_world - state.v_world;
  const Eigen::Vector3d acceleration = reference.a_world + o.position_gain_1_s2.cwiseProduct(e_p) +
                                       o.velocity_gain_1_s.cwiseProduct(e_v) +
                                       Eigen::Vector3d(0.0, 0.0, o.gravity_m_s2);
  const Eigen::Matrix3d drag_world_n_s_m = R * o.rotor_drag_n_s_m.asDiagonal() * R.transpose();
  const Eigen::Vector3d drag_n = drag_world_n_s_m * reference.v_world;
  const Eigen::Vector3d demand_n = o.mass_kg * acceleration + drag_n;
  if (!demand_n.allFinite()) return safeHover(state);  // finite inputs so large they overflow
  const LimitedForce force = limitForce(demand_n);

  const double force_n = force.force_world_n.norm();  // ≥ T_min > 0
  const Eigen::Matrix3d R_d = desiredAttitude(force.force_world_n / force_n, yaw_rad);
  const double projected_n = force.force_world_n.dot(R.col(2));

  ControlCommand command;
  command.collective_thrust_n = std::clamp(projected_n, o.min_thrust_n, o.max_thrust_n);
  command.q_world_body_desired = Eigen::Quaterniond(R_d);
  const Eigen::Vector3d force_rate_n_s = o.mass_kg * reference.j_world + drag_world_n_s_m * reference.a_world;
  command.omega_body_feedforward = bodyRateFeedforward(R_d, force_rate_n_s, force_n, yaw_rad, yaw_rate_rad_s,
                                                       !force.thrust_limited && !force.tilt_limited);
  command.thrust_limited = force.thrust_limited || command.collective_thrust_n != projected_n;
  command.tilt_limited = force.tilt_limited;
  command.valid = true;
  return command;
}

}  // namespace quadtrack::control
