#include "vio/imu_spike_filter.hpp"

#include <cmath>
#include <stdexcept>

#include "common/validation.hpp"

namespace quadtrack::vio {

bool ImuSpikeFilterOptions::isValid(std::string* error) const {
  if (!(max_accel_step_m_s2 > 0.0 && std::isfinite(max_accel_step_m_s2))) {
    return common::reportInvalid(error, "max_accel_step_m_s2 must be finite and > 0");
  }
  if (!(max_gyro_step_rad_s > 0.0 && std::isfinite(max_gyro_step_rad_s))) {
    return common::reportInvalid(error, "max_gyro_step_rad_s must be finite and > 0");
  }
  return true;
}

ImuSpikeFilter::ImuSpikeFilter(const ImuSpikeFilterOptions& options) : options_(options) {
  std::string error;
  if (!options.isValid(&error)) throw std::invalid_argument("imu spike filter: " + error);
}

bool ImuSpikeFilter::agrees(const common::ImuSample& a, const common::ImuSample& b) const {
  return (a.accel_imu - b.accel_imu).norm() <= options_.max_accel_step_m_s2 &&
         (a.gyro_imu - b.gyro_imu).norm() <= options_.max_gyro_step_rad_s;
}

std::vector<common::ImuSample> ImuSpikeFilter::push(const common::ImuSample& sample) {
  if (!last_good_ || (!held_ && agrees(sample, *last_good_))) {
    last_good_ = sample;
    return {sample};
  }
  if (!held_) {
    held_ = sample;
    return {};
  }
  const common::ImuSample held = *held_;
  held_.reset();
  if (agrees(sample, held)) {
    // Two readings agree on the change: it was real.
    last_good_ = sample;
    return {held, sample};
  }
  ++rejected_;
  if (agrees(sample, *last_good_)) {
    last_good_ = sample;
    return {sample};
  }
  // Neither the spike's neighbour nor the last good reading: this one is suspect in turn.
  held_ = sample;
  return {};
}

}  // namespace quadtrack::vio
