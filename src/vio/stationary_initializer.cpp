#include "vio/stationary_initializer.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include <fmt/format.h>

#include "common/rotation.hpp"
#include "common/validation.hpp"

namespace quadtrack::vio {

bool StationaryInitializerOptions::isValid(std::string* error) const {
  const auto positive = [](double value) { return std::isfinite(value) && value > 0.0; };
  if (!positive(window_s)) return common::reportInvalid(error, "window_s must be > 0");
  if (!positive(max_feature_motion_px)) return common::reportInvalid(error, "max_feature_motion_px must be > 0");
  if (min_common_features < 1) return common::reportInvalid(error, "min_common_features must be >= 1");
  if (!positive(max_accel_std_m_s2)) return common::reportInvalid(error, "max_accel_std_m_s2 must be > 0");
  if (!positive(max_gyro_std_rad_s)) return common::reportInvalid(error, "max_gyro_std_rad_s must be > 0");
  if (!positive(max_gyro_mean_rad_s)) return common::reportInvalid(error, "max_gyro_mean_rad_s must be > 0");
  if (!positive(gravity_m_s2)) return common::reportInvalid(error, "gravity_m_s2 must be > 0");
  if (!positive(max_gravity_mismatch_m_s2)) return common::reportInvalid(error, "max_gravity_mismatch_m_s2 must be > 0");
  return true;
}

StationaryInitialization initializeStationary(const std::vector<common::ImuSample>& samples, std::int64_t t_ns,
                                              const StationaryInitializerOptions& options) {
  StationaryInitialization result;
  const std::int64_t window_ns = std::llround(options.window_s * 1e9);
  const auto first = std::lower_bound(samples.begin(), samples.end(), t_ns - window_ns,
                                      [](const common::ImuSample& s, std::int64_t t) { return s.t_ns < t; });
  const auto last = std::upper_bound(samples.begin(), samples.end(), t_ns,
                                     [](std::int64_t t, const common::ImuSample& s) { return t < s.t_ns; });
  if (last - first < 2 || (last - 1)->t_ns - first->t_ns < window_ns * 9 / 10) {
    result.reason = fmt::format("waiting for {:.2f} s of IMU history", options.window_s);
    return result;
  }
  Eigen::Vector3d accel_mean = Eigen::Vector3d::Zero(), gyro_mean = Eigen::Vector3d::Zero();
  for (auto it = first; it != last; ++it) {
    accel_mean += it->accel_imu;
    gyro_mean += it->gyro_imu;
  }
  const double count = static_cast<double>(last - first);
  accel_mean /= count;
  gyro_mean /= count;
  Eigen::Vector3d accel_var = Eigen::Vector3d::Zero(), gyro_var = Eigen::Vector3d::Zero();
  for (auto it = first; it != last; ++it) {
    accel_var += (it->accel_imu - accel_mean).cwiseAbs2();
    gyro_var += (it->gyro_imu - gyro_mean).cwiseAbs2();
  }
  result.accel_std_m_s2 = (accel_var / (count - 1.0)).cwiseSqrt();
  result.gyro_std_rad_s = (gyro_var / (count - 1.0)).cwiseSqrt();

  if (result.accel_std_m_s2.maxCoeff() > options.max_accel_std_m_s2) {
    result.reason = fmt::format("moving: specific-force std {:.3f} m/s² > {:.3f}", result.accel_std_m_s2.maxCoeff(),
                                options.max_accel_std_m_s2);
    return result;
  }
  if (result.gyro_std_rad_s.maxCoeff() > options.max_gyro_std_rad_s || gyro_mean.norm() > options.max_gyro_mean_rad_s) {
    result.reason = fmt::format("rotating: rate std {:.3f} rad/s, mean {:.3f} rad/s", result.gyro_std_rad_s.maxCoeff(),
                                gyro_mean.norm());
    return result;
  }
  const double mismatch = std::abs(accel_mean.norm() - options.gravity_m_s2);
  if (mismatch > options.max_gravity_mismatch_m_s2) {
    result.reason = fmt::format("specific force {:.3f} m/s² is not |g| = {:.3f}", accel_mean.norm(), options.gravity_m_s2);
    return result;
  }
  // At rest the accelerometer reads R_world_bodyᵀ (0, 0, |g|) + b_a: the rotation that takes
  // the measured direction to world up, with the bias along it taking the magnitude's excess.
  const Eigen::Vector3d up_body = accel_mean.normalized();
  const Eigen::Quaterniond q_level = common::rotationBetween(up_body, Eigen::Vector3d::UnitZ());
  result.state.q_world_body = (common::yawQuaternion(-common::yawOf(q_level)) * q_level).normalized();
  result.state.bias.gyroscope = gyro_mean;
  result.state.bias.accelerometer = (accel_mean.norm() - options.gravity_m_s2) * up_body;
  result.ok = true;
  return result;
}

std::optional<double> medianFeatureMotionPx(const TrackedFrame& earlier, const TrackedFrame& later, double focal_px,
                                            int* common_features) {
  std::unordered_map<std::int64_t, Eigen::Vector2d> earlier_xy;
  for (const TrackedFeature& feature : earlier.features) earlier_xy.emplace(feature.id, feature.xy_left_norm);
  std::vector<double> motion_px;
  for (const TrackedFeature& feature : later.features) {
    const auto seen = earlier_xy.find(feature.id);
    if (seen != earlier_xy.end()) motion_px.push_back(focal_px * (feature.xy_left_norm - seen->second).norm());
  }
  *common_features = static_cast<int>(motion_px.size());
  if (motion_px.empty()) return std::nullopt;
  const auto middle = motion_px.begin() + static_cast<std::ptrdiff_t>(motion_px.size() / 2);
  std::nth_element(motion_px.begin(), middle, motion_px.end());
  return *middle;
}

}  // namespace quadtrack::vio
