#include "vio/imu_preintegration.hpp"

#include <algorithm>
#include <cmath>

#include "common/rotation.hpp"
#include "common/validation.hpp"
#include "vio/euroc_dataset.hpp"

namespace quadtrack::vio {

namespace {

using common::skew;
using Eigen::Matrix3d;
using Eigen::Vector3d;

bool isFinite(const common::ImuSample& sample) {
  return sample.accel_imu.allFinite() && sample.gyro_imu.allFinite();
}

// Deviation of `bias` from `reference`, stacked [δb_g, δb_a].
Eigen::Matrix<double, 6, 1> biasDelta(const ImuBias& bias, const ImuBias& reference) {
  Eigen::Matrix<double, 6, 1> delta;
  delta << bias.gyroscope - reference.gyroscope, bias.accelerometer - reference.accelerometer;
  return delta;
}

}  // namespace

bool ImuNoise::isValid(std::string* error) const {
  const auto bad = [](double value) { return !std::isfinite(value) || value < 0.0; };
  if (bad(gyroscope_noise_density)) return common::reportInvalid(error, "gyroscope_noise_density must be >= 0");
  if (bad(accelerometer_noise_density)) return common::reportInvalid(error, "accelerometer_noise_density must be >= 0");
  if (bad(gyroscope_random_walk)) return common::reportInvalid(error, "gyroscope_random_walk must be >= 0");
  if (bad(accelerometer_random_walk)) return common::reportInvalid(error, "accelerometer_random_walk must be >= 0");
  if (bad(gap_interval_s) || gap_interval_s == 0.0) return common::reportInvalid(error, "gap_interval_s must be > 0");
  if (bad(gap_angular_acceleration_rad_s2)) {
    return common::reportInvalid(error, "gap_angular_acceleration_rad_s2 must be >= 0");
  }
  if (bad(gap_jerk_m_s3)) return common::reportInvalid(error, "gap_jerk_m_s3 must be >= 0");
  return true;
}

ImuNoise ImuNoise::fromEuroc(const EurocImu& imu) {
  ImuNoise noise;
  noise.gyroscope_noise_density = imu.gyroscope_noise_density;
  noise.accelerometer_noise_density = imu.accelerometer_noise_density;
  noise.gyroscope_random_walk = imu.gyroscope_random_walk;
  noise.accelerometer_random_walk = imu.accelerometer_random_walk;
  return noise;
}

ImuPreintegration::ImuPreintegration(const common::ImuSample& first, const ImuBias& linearisation_bias,
                                     const ImuNoise& noise)
    : noise_(noise), linearisation_bias_(linearisation_bias), samples_{first} {}

bool ImuPreintegration::add(const common::ImuSample& next, double reading_spacing_s) {
  if (next.t_ns <= samples_.back().t_ns || !isFinite(next)) return false;
  const double dt = 1e-9 * static_cast<double>(next.t_ns - samples_.back().t_ns);
  const double spacing_s = std::max(reading_spacing_s, dt);
  integrateInterval(samples_.back(), next, spacing_s);
  samples_.push_back(next);
  reading_spacings_s_.push_back(spacing_s);
  return true;
}

void ImuPreintegration::reset() {
  delta_time_s_ = 0.0;
  delta_R_.setIdentity();
  delta_v_.setZero();
  delta_p_.setZero();
  covariance_.setZero();
  bias_jacobian_.setZero();
}

void ImuPreintegration::repropagate(const ImuBias& bias) {
  linearisation_bias_ = bias;
  reset();
  for (std::size_t k = 1; k < samples_.size(); ++k) integrateInterval(samples_[k - 1], samples_[k], reading_spacings_s_[k - 1]);
}

bool ImuPreintegration::needsRepropagation(const ImuBias& bias, double gyroscope_threshold_rad_s,
                                           double accelerometer_threshold_m_s2) const {
  return (bias.gyroscope - linearisation_bias_.gyroscope).norm() > gyroscope_threshold_rad_s ||
         (bias.accelerometer - linearisation_bias_.accelerometer).norm() > accelerometer_threshold_m_s2;
}

// One midpoint step from sample `from` to `to`, and the exact linearisation of that step for
// the error state and the bias Jacobians:
//   ω = ½(ω₀ + ω₁) − b_g,   ΔR' = ΔR Exp(ω dt),
//   a = ½(ΔR (a₀ − b_a) + ΔR' (a₁ − b_a)),   Δp' = Δp + Δv dt + ½ a dt²,   Δv' = Δv + a dt.
void ImuPreintegration::integrateInterval(const common::ImuSample& from, const common::ImuSample& to,
                                          double reading_spacing_s) {
  const double dt = 1e-9 * static_cast<double>(to.t_ns - from.t_ns);
  const Vector3d omega = 0.5 * (from.gyro_imu + to.gyro_imu) - linearisation_bias_.gyroscope;
  const Vector3d phi = omega * dt;
  const Matrix3d R_step = common::expSO3(phi);
  const Matrix3d J_right = common::rightJacobianSO3(phi);
  const Matrix3d R0 = delta_R_;
  const Matrix3d R1 = delta_R_ * R_step;
  const Vector3d a0 = from.accel_imu - linearisation_bias_.accelerometer;
  const Vector3d a1 = to.accel_imu - linearisation_bias_.accelerometer;
  const Vector3d a_mid = 0.5 * (R0 * a0 + R1 * a1);

  delta_p_ += delta_v_ * dt + 0.5 * a_mid * dt * dt;
  delta_v_ += a_mid * dt;
  delta_R_ = Eigen::Quaterniond(R1).normalized().toRotationMatrix();
  delta_time_s_ += dt;

  // Sensitivity of the midpoint acceleration to δφ (old), δb_g and δb_a, from
  // δφ' = R_stepᵀ δφ − J_r dt δb_g and ∂(R (a − b_a))/∂δφ = −R [a]×.
  const Matrix3d dA_dphi = -0.5 * R0 * skew(a0) - 0.5 * R1 * skew(a1) * R_step.transpose();
  const Matrix3d dA_dbg = 0.5 * R1 * skew(a1) * J_right * dt;
  const Matrix3d dA_dba = -0.5 * (R0 + R1);

  Matrix15d F = Matrix15d::Identity();
  F.block<3, 3>(kPosition, kRotation) = 0.5 * dt * dt * dA_dphi;
  F.block<3, 3>(kPosition, kVelocity) = Matrix3d::Identity() * dt;
  F.block<3, 3>(kPosition, kGyroBias) = 0.5 * dt * dt * dA_dbg;
  F.block<3, 3>(kPosition, kAccelBias) = 0.5 * dt * dt * dA_dba;
  F.block<3, 3>(kRotation, kRotation) = R_step.transpose();
  F.block<3, 3>(kRotation, kGyroBias) = -J_right * dt;
  F.block<3, 3>(kVelocity, kRotation) = dt * dA_dphi;
  F.block<3, 3>(kVelocity, kGyroBias) = dt * dA_dbg;
  F.block<3, 3>(kVelocity, kAccelBias) = dt * dA_dba;

  // White noise n_g, n_a of the step's mean rate and specific force (discrete variance
  // σ²/dt), and the biases' random walks (variance σ² dt). Consecutive midpoint steps share
  // a sample, but over many steps the integrated variance matches independent steps.
  Eigen::Matrix<double, 15, 12> G = Eigen::Matrix<double, 15, 12>::Zero();
  G.block<3, 3>(kPosition, 0) = 0.5 * dt * dt * dA_dbg;
  G.block<3, 3>(kPosition, 3) = 0.5 * dt * dt * dA_dba;
  G.block<3, 3>(kRotation, 0) = -J_right * dt;
  G.block<3, 3>(kVelocity, 0) = dt * dA_dbg;
  G.block<3, 3>(kVelocity, 3) = dt * dA_dba;
  G.block<3, 3>(kGyroBias, 6).setIdentity();
  G.block<3, 3>(kAccelBias, 9).setIdentity();
  Eigen::Matrix<double, 12, 1> q;
  double gyro_var = noise_.gyroscope_noise_density * noise_.gyroscope_noise_density / dt;
  double accel_var = noise_.accelerometer_noise_density * noise_.accelerometer_noise_density / dt;
  if (reading_spacing_s > noise_.gap_interval_s) {
    // Lost readings: the interpolation's error over the gap T (ImuNoise::gap_interval_s), a
    // mean-rate variance (α·T/2)² over T shared out over the gap's pieces as T/dt each, so
    // that a gap cut by frame times adds what the whole gap does.
    const double T = reading_spacing_s;
    gyro_var += std::pow(0.5 * noise_.gap_angular_acceleration_rad_s2 * T, 2) * T / dt;
    accel_var += std::pow(0.5 * noise_.gap_jerk_m_s3 * T, 2) * T / dt;
  }
  const double gyro_walk_var = noise_.gyroscope_random_walk * noise_.gyroscope_random_walk * dt;
  const double accel_walk_var = noise_.accelerometer_random_walk * noise_.accelerometer_random_walk * dt;
  q << Vector3d::Constant(gyro_var), Vector3d::Constant(accel_var), Vector3d::Constant(gyro_walk_var),
      Vector3d::Constant(accel_walk_var);

  covariance_ = F * covariance_ * F.transpose() + G * q.asDiagonal() * G.transpose();
  bias_jacobian_ = F.topLeftCorner<9, 9>() * bias_jacobian_ + F.topRightCorner<9, 6>();
}

Matrix3d ImuPreintegration::correctedDeltaRotation(const ImuBias& bias) const {
  const Eigen::Matrix<double, 6, 1> delta = biasDelta(bias, linearisation_bias_);
  return delta_R_ * common::expSO3(bias_jacobian_.block<3, 3>(kRotation, 0) * delta.head<3>());
}

Vector3d ImuPreintegration::correctedDeltaVelocity(const ImuBias& bias) const {
  return delta_v_ + bias_jacobian_.block<3, 6>(kVelocity, 0) * biasDelta(bias, linearisation_bias_);
}

Vector3d ImuPreintegration::correctedDeltaPosition(const ImuBias& bias) const {
  return delta_p_ + bias_jacobian_.block<3, 6>(kPosition, 0) * biasDelta(bias, linearisation_bias_);
}

// eq. (6), with the rotation residual Log(ΔR̂ᵀ R_iᵀ R_j) (the paper's formula omits R_j).
Vector15d ImuPreintegration::residual(const NavState& state_i, const NavState& state_j,
                                      const Vector3d& g_world) const {
  const Matrix3d R_i = state_i.q_world_body.toRotationMatrix();
  const Matrix3d R_j = state_j.q_world_body.toRotationMatrix();
  const double dt = delta_time_s_;
  Vector15d r;
  r.segment<3>(kPosition) =
      R_i.transpose() * (state_j.p_world_body - state_i.p_world_body - state_i.v_world * dt - 0.5 * g_world * dt * dt) -
      correctedDeltaPosition(state_i.bias);
  r.segment<3>(kRotation) = common::logSO3(correctedDeltaRotation(state_i.bias).transpose() * R_i.transpose() * R_j);
  r.segment<3>(kVelocity) =
      R_i.transpose() * (state_j.v_world - state_i.v_world - g_world * dt) - correctedDeltaVelocity(state_i.bias);
  r.segment<3>(kGyroBias) = state_j.bias.gyroscope - state_i.bias.gyroscope;
  r.segment<3>(kAccelBias) = state_j.bias.accelerometer - state_i.bias.accelerometer;
  return r;
}

common::ImuSample interpolateImu(const common::ImuSample& a, const common::ImuSample& b, std::int64_t t_ns) {
  if (b.t_ns == a.t_ns) return a;
  const double s = static_cast<double>(t_ns - a.t_ns) / static_cast<double>(b.t_ns - a.t_ns);
  common::ImuSample sample;
  sample.t_ns = t_ns;
  sample.accel_imu = (1.0 - s) * a.accel_imu + s * b.accel_imu;
  sample.gyro_imu = (1.0 - s) * a.gyro_imu + s * b.gyro_imu;
  return sample;
}

std::optional<ImuPreintegration> preintegrate(const std::vector<common::ImuSample>& samples, std::int64_t t0_ns,
                                              std::int64_t t1_ns, const ImuBias& bias, const ImuNoise& noise) {
  if (t1_ns <= t0_ns || samples.empty() || samples.front().t_ns > t0_ns || samples.back().t_ns < t1_ns) {
    return std::nullopt;
  }
  // First sample at or after t0; the one before it (if any) brackets t0.
  const auto later = [](const common::ImuSample& sample, std::int64_t t) { return sample.t_ns < t; };
  auto it = std::lower_bound(samples.begin(), samples.end(), t0_ns, later);
  const common::ImuSample start = it->t_ns == t0_ns ? *it : interpolateImu(*(it - 1), *it, t0_ns);
  ImuPreintegration preintegration(start, bias, noise);
  if (!isFinite(start)) return std::nullopt;
  // Each piece knows the spacing of the readings around it, so that a gap cut at t0 or t1
  // is still a gap (ImuNoise::gap_interval_s).
  const auto spacingAround = [&](auto reading) {
    return reading == samples.begin() ? 0.0 : 1e-9 * static_cast<double>(reading->t_ns - (reading - 1)->t_ns);
  };
  for (; it != samples.end() && it->t_ns < t1_ns; ++it) {
    if (it->t_ns == t0_ns) continue;
    if (!preintegration.add(*it, spacingAround(it))) return std::nullopt;
  }
  const common::ImuSample end = it->t_ns == t1_ns ? *it : interpolateImu(*(it - 1), *it, t1_ns);
  if (!preintegration.add(end, spacingAround(it))) return std::nullopt;
  return preintegration;
}

}  // namespace quadtrack::vio
