#include "vio/imu_propagator.hpp"

#include <cmath>

#include "common/rotation.hpp"

namespace quadtrack::vio {
namespace {

bool isFinite(const common::ImuSample& sample) { return sample.accel_imu.allFinite() && sample.gyro_imu.allFinite(); }

// Constant velocity and body rate from `from` over dt (no readings there yet).
PropagatedState hold(const PropagatedState& from, std::int64_t t_ns) {
  PropagatedState held = from;
  const double dt_s = static_cast<double>(t_ns - from.t_ns) * 1e-9;
  held.t_ns = t_ns;
  held.state.p_world_body += from.state.v_world * dt_s;
  held.state.q_world_body = common::integrateBodyRate(from.state.q_world_body, from.omega_body, dt_s);
  return held;
}

}  // namespace

bool ImuPropagator::addImu(const common::ImuSample& sample) {
  if (!isFinite(sample)) return false;
  if (!imu_.empty() && sample.t_ns <= imu_.back().t_ns) return false;
  imu_.push_back(sample);
  advanceHead();
  return true;
}

void ImuPropagator::reset(std::int64_t t_ns, const NavState& state) {
  // Keep the last reading at or before t_ns: the interpolation at the origin needs it.
  while (imu_.size() >= 2 && imu_[1].t_ns <= t_ns) imu_.pop_front();
  origin_ = PropagatedState{t_ns, state, Eigen::Vector3d::Zero()};
  head_ = *origin_;
  head_index_ = 0;
  head_reading_valid_ = !imu_.empty();
  if (imu_.empty()) return;
  head_reading_ = readingAtOrigin();
  if (imu_.front().t_ns <= t_ns) head_index_ = 1;
  head_.omega_body = head_reading_.gyro_imu - state.bias.gyroscope;
  advanceHead();
}

common::ImuSample ImuPropagator::readingAtOrigin() const {
  // Interpolated between the readings around the origin; with nothing before it, the first
  // reading held back to it.
  common::ImuSample reading =
      imu_.front().t_ns <= origin_->t_ns && imu_.size() >= 2 ? interpolateImu(imu_[0], imu_[1], origin_->t_ns) : imu_.front();
  reading.t_ns = origin_->t_ns;
  return reading;
}

void ImuPropagator::advanceHead() {
  if (!origin_) return;
  for (; head_index_ < imu_.size(); ++head_index_) {
    const common::ImuSample& next = imu_[head_index_];
    if (!head_reading_valid_) {
      // The first reading since an origin set before any: it holds back to the origin.
      head_reading_ = next;
      head_reading_.t_ns = head_.t_ns;
      head_reading_valid_ = true;
      head_.omega_body = next.gyro_imu - head_.state.bias.gyroscope;
    }
    if (next.t_ns <= head_.t_ns) continue;
    head_ = integrate(head_, head_reading_, next);
    head_reading_ = next;
  }
}

PropagatedState ImuPropagator::integrate(const PropagatedState& from, const common::ImuSample& at_from,
                                         const common::ImuSample& next) const {
  const ImuBias& bias = from.state.bias;
  const double dt_s = static_cast<double>(next.t_ns - from.t_ns) * 1e-9;
  const Eigen::Vector3d omega_mid = 0.5 * (at_from.gyro_imu + next.gyro_imu) - bias.gyroscope;
  PropagatedState to = from;
  to.t_ns = next.t_ns;
  to.state.q_world_body = common::integrateBodyRate(from.state.q_world_body, omega_mid, dt_s);
  const Eigen::Vector3d a_world = 0.5 * (from.state.q_world_body * (at_from.accel_imu - bias.accelerometer) +
                                         to.state.q_world_body * (next.accel_imu - bias.accelerometer)) +
                                  gravity_world_;
  to.state.p_world_body += from.state.v_world * dt_s + 0.5 * a_world * dt_s * dt_s;
  to.state.v_world += a_world * dt_s;
  to.omega_body = next.gyro_imu - bias.gyroscope;
  return to;
}

std::optional<PropagatedState> ImuPropagator::stateAt(std::int64_t t_ns) const {
  if (!origin_) return std::nullopt;
  if (t_ns <= origin_->t_ns) return origin_;
  if (t_ns >= head_.t_ns) return hold(head_, t_ns);
  // A time inside the replayed readings: integrate from the origin up to it.
  PropagatedState state = *origin_;
  common::ImuSample reading = readingAtOrigin();
  for (const common::ImuSample& next : imu_) {
    if (next.t_ns <= state.t_ns) continue;
    if (next.t_ns > t_ns) {
      const common::ImuSample at_t = interpolateImu(reading, next, t_ns);
      return integrate(state, reading, at_t);
    }
    state = integrate(state, reading, next);
    reading = next;
  }
  return hold(state, t_ns);
}

}  // namespace quadtrack::vio
