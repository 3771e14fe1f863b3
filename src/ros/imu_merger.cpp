#include "ros/imu_merger.hpp"

namespace quadtrack::ros {

ImuMerger::ImuMerger(std::size_t max_pending) : max_pending_(max_pending == 0 ? 1 : max_pending) {}

std::vector<common::ImuSample> ImuMerger::addAccel(std::int64_t t_ns, const Eigen::Vector3d& accel) {
  std::vector<common::ImuSample> out;
  if (!accel_.empty() && t_ns <= accel_.back().t_ns) {
    ++counts_.accel_out_of_order;
    return out;
  }
  accel_.push_back({t_ns, accel});
  // Without gyroscope readings the history would grow for ever; the bound is generous
  // (a gyroscope stream lagging by max_pending accelerometer readings).
  while (accel_.size() > max_pending_ + 1) accel_.pop_front();
  drain(out);
  return out;
}

std::vector<common::ImuSample> ImuMerger::addGyro(std::int64_t t_ns, const Eigen::Vector3d& gyro) {
  std::vector<common::ImuSample> out;
  if (have_gyro_ && t_ns <= last_gyro_ns_) {
    ++counts_.gyro_out_of_order;
    return out;
  }
  have_gyro_ = true;
  last_gyro_ns_ = t_ns;
  pending_gyro_.push_back({t_ns, gyro});
  while (pending_gyro_.size() > max_pending_) {
    pending_gyro_.pop_front();
    ++counts_.gyro_overflow;
  }
  drain(out);
  return out;
}

void ImuMerger::drain(std::vector<common::ImuSample>& out) {
  while (!pending_gyro_.empty() && !accel_.empty()) {
    const Reading& gyro = pending_gyro_.front();
    // accel_.front() is at or before every gyroscope reading still to come, except before the
    // first accelerometer reading: what is older than it can never be interpolated.
    if (gyro.t_ns < accel_.front().t_ns) {
      ++counts_.gyro_before_accel;
      pending_gyro_.pop_front();
      continue;
    }
    if (accel_.back().t_ns < gyro.t_ns) break;  // wait for the accelerometer reading after it
    std::size_t i = 0;
    while (i + 1 < accel_.size() && accel_[i + 1].t_ns <= gyro.t_ns) ++i;
    // accel_[i] is the last at or before the gyroscope stamp; accel_[i + 1] (when it exists) is after it.
    common::ImuSample sample;
    sample.t_ns = gyro.t_ns;
    sample.gyro_imu = gyro.value;
    if (accel_[i].t_ns == gyro.t_ns || i + 1 == accel_.size()) {
      sample.accel_imu = accel_[i].value;
    } else {
      const Reading& a0 = accel_[i];
      const Reading& a1 = accel_[i + 1];
      const double w = static_cast<double>(gyro.t_ns - a0.t_ns) / static_cast<double>(a1.t_ns - a0.t_ns);
      sample.accel_imu = a0.value + w * (a1.value - a0.value);
    }
    out.push_back(sample);
    ++counts_.merged;
    pending_gyro_.pop_front();
    // The next gyroscope reading is later: keep the last accelerometer reading at or before this one.
    while (accel_.size() >= 2 && accel_[1].t_ns <= sample.t_ns) accel_.pop_front();
  }
}

}  // namespace quadtrack::ros
