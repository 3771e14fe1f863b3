#include "system/vio_odometry.hpp"

#include <cmath>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>

#include "common/rotation.hpp"
#include "common/validation.hpp"

namespace quadtrack::system {

namespace {

vio::NavState mapped(const Eigen::Isometry3d& T_map_vio, const vio::NavState& state_vio) {
  vio::NavState state = state_vio;
  const Eigen::Quaterniond q_map_vio(T_map_vio.linear());
  state.p_world_body = T_map_vio * state_vio.p_world_body;
  state.q_world_body = (q_map_vio * state_vio.q_world_body).normalized();
  state.v_world = q_map_vio * state_vio.v_world;
  return state;
}

}  // namespace

VioOdometryOptions VioOdometryOptions::loopDefaults() {
  VioOdometryOptions options;
  options.vio.estimator.max_solver_time_s = 10.0;
  return options;
}

bool VioOdometryOptions::isValid(std::string* error) const {
  std::string inner;
  if (!vio.isValid(&inner)) return common::reportInvalid(error, "vio." + inner);
  if (!imu_spike_filter.isValid(&inner)) return common::reportInvalid(error, "imu_spike_filter." + inner);
  if (!(latency_s >= 0.0) || latency_s > 1.0) return common::reportInvalid(error, "vio latency must lie in [0, 1] s");
  if (!(warmup_s >= 0.0) || warmup_s > 10.0) return common::reportInvalid(error, "vio warmup must lie in [0, 10] s");
  if (!(max_imu_wait_s >= 0.0) || max_imu_wait_s > 10.0) {
    return common::reportInvalid(error, "vio max_imu_wait_s must lie in [0, 10] s");
  }
  if (!(max_estimate_age_s > latency_s) || max_estimate_age_s > 10.0) {
    return common::reportInvalid(error, "vio max_estimate_age_s (loop.vio.max_estimate_age) must lie in (latency, 10] s");
  }
  return true;
}

VioOdometry::VioOdometry(const VioOdometryOptions& options, const VioRig& rig, const KnownStart& start,
                         double gravity_m_s2)
    : options_(options),
      T_body_imu_(rig.imu.T_body_imu),
      vio_(options.vio.tracker, vio::estimatorOptionsFor(options.vio, rig.imu), rig.left, rig.right),
      propagator_(gravity_m_s2),
      imu_spike_filter_(options.imu_spike_filter),
      latency_ns_(std::llround(options.latency_s * 1e9)),
      worker_(options.threaded) {
  std::string error;
  if (!options.isValid(&error)) throw std::invalid_argument("vio odometry: " + error);
  // Dead reckoning from the take-off pose until the VIO tracks: at rest, biases unknown (0).
  Eigen::Isometry3d T_map_body = Eigen::Isometry3d::Identity();
  T_map_body.linear() = start.q_world_body.toRotationMatrix();
  T_map_body.translation() = start.p_world;
  const Eigen::Isometry3d T_map_imu = T_map_body * T_body_imu_;
  vio::NavState initial;
  initial.p_world_body = T_map_imu.translation();
  initial.q_world_body = Eigen::Quaterniond(T_map_imu.linear()).normalized();
  propagator_.reset(start.t_ns, initial);
  estimate_.p_world = start.p_world;
  estimate_.q_world_body = start.q_world_body;
}

void VioOdometry::addImu(const common::ImuSample& sample) {
  for (const common::ImuSample& passed : imu_spike_filter_.push(sample)) addFilteredImu(passed);
  report_.imu_spikes_rejected = imu_spike_filter_.rejected();
}

void VioOdometry::addFilteredImu(const common::ImuSample& sample) {
  if (!propagator_.addImu(sample)) return;
  last_imu_ns_ = sample.t_ns;
  worker_.submit([this, sample] { vio_.addImu(sample); });
  while (!waiting_pairs_.empty() && waiting_pairs_.front().t_ns <= last_imu_ns_) {
    submitPair(std::move(waiting_pairs_.front()));
    waiting_pairs_.pop_front();
  }
}

void VioOdometry::addStereoPair(std::int64_t stamp_ns, common::GrayImage left, common::GrayImage right) {
  // The exposure's time on the IMU's clock, as far as the VIO was told the offset.
  const std::int64_t t_ns = stamp_ns - std::llround(options_.vio.camera_time_offset_s * 1e9);
  WaitingPair pair{t_ns, std::move(left), std::move(right)};
  // The preintegration needs a reading at or after the pair's time. One the IMU has reached
  // is older than every waiting pair: it goes first.
  if (t_ns <= last_imu_ns_) {
    submitPair(std::move(pair));
    return;
  }
  // The IMU is behind (it always is for a moment, and for longer in a gap of its readings):
  // the pairs wait in order, up to max_imu_wait_s.
  waiting_pairs_.push_back(std::move(pair));
  const std::int64_t max_wait_ns = std::llround(options_.max_imu_wait_s * 1e9);
  while (waiting_pairs_.back().t_ns - waiting_pairs_.front().t_ns > max_wait_ns) {
    submitPair(std::move(waiting_pairs_.front()));
    waiting_pairs_.pop_front();
  }
}

void VioOdometry::submitPair(WaitingPair pair) {
  const std::int64_t t_ns = pair.t_ns;
  auto shared = std::make_shared<WaitingPair>(std::move(pair));
  pending_.push_back({t_ns, worker_.submit([this, shared] {
                        return vio_.addStereoPair(shared->t_ns, shared->left, shared->right);
                      })});
}

void VioOdometry::advance(std::int64_t t_ns, const sim::QuadrotorState& /*truth*/) {
  while (!pending_.empty() && pending_.front().t_ns + latency_ns_ <= t_ns) {
    const vio::VioFrameResult result = pending_.front().result.get();
    pending_.pop_front();
    apply(t_ns, result);
  }
  const std::int64_t age_ns = t_ns - last_tracked_pair_ns_;
  if (status_ == OdometryStatus::kTracking && age_ns > std::llround(options_.max_estimate_age_s * 1e9)) {
    status_ = OdometryStatus::kLost;
    lost_since_ns_ = t_ns;
    emit(t_ns, "vio_stale",
         fmt::format("no tracked pair for {:.2f} s; holding on the IMU-propagated state", static_cast<double>(age_ns) * 1e-9));
  }
  const std::optional<vio::PropagatedState> propagated = propagator_.stateAt(t_ns);
  if (!propagated) return;
  estimate_ = vehicleStateOf(*propagated);
}

std::optional<control::VehicleState> VioOdometry::estimateAt(std::int64_t t_ns) const {
  const std::optional<vio::PropagatedState> propagated = propagator_.stateAt(t_ns);
  if (!propagated) return std::nullopt;
  return vehicleStateOf(*propagated);
}

control::VehicleState VioOdometry::vehicleStateOf(const vio::PropagatedState& propagated) const {
  // The VIO's body is the IMU: move its pose, velocity and rate to the vehicle's body.
  const vio::NavState& imu = propagated.state;
  const Eigen::Matrix3d R_body_imu = T_body_imu_.linear();
  const Eigen::Vector3d p_imu_body = -(R_body_imu.transpose() * T_body_imu_.translation());
  control::VehicleState state;
  state.p_world = imu.p_world_body + imu.q_world_body * p_imu_body;
  state.q_world_body = (imu.q_world_body * Eigen::Quaterniond(R_body_imu.transpose())).normalized();
  state.v_world = imu.v_world + imu.q_world_body * propagated.omega_body.cross(p_imu_body);
  state.omega_body = R_body_imu * propagated.omega_body;
  return state;
}

void VioOdometry::apply(std::int64_t now_ns, const vio::VioFrameResult& result) {
  ++report_.frames;
  report_.front_end_total_ms += result.front_end_ms;
  report_.back_end_total_ms += result.back_end_ms;
  report_.frame_times_ms.push(result.front_end_ms + result.back_end_ms);
  if (!result.ok()) {
    emit(now_ns, "vio_frame_refused", result.message);
    return;
  }
  switch (result.estimate.status) {
    case vio::EstimatorStatus::kTracking: onTracking(now_ns, result.estimate); return;
    case vio::EstimatorStatus::kReset:
      ++report_.resets;
      if (status_ != OdometryStatus::kLost) lost_since_ns_ = now_ns;
      status_ = OdometryStatus::kLost;
      emit(now_ns, "vio_reset", result.estimate.message + "; holding on the IMU-propagated state");
      return;
    case vio::EstimatorStatus::kInitializing: return;
  }
}

void VioOdometry::onTracking(std::int64_t now_ns, const vio::EstimatorOutput& output) {
  ++report_.tracking_frames;
  if (!T_map_vio_) {
    registerWorld(output.state, output.t_ns);
    emit(now_ns, "vio_initialised",
         fmt::format("tracking since the pair at {:.3f} s", static_cast<double>(output.t_ns) * 1e-9));
  } else if (reregister_) {
    registerWorld(output.state, output.t_ns);
    reregister_ = false;
    emit(now_ns, "vio_recovered",
         fmt::format("initialised again after {:.2f} s, its world registered on the IMU-propagated state",
                     static_cast<double>(now_ns - lost_since_ns_) * 1e-9));
  } else if (status_ == OdometryStatus::kLost) {
    emit(now_ns, "vio_recovered",
         fmt::format("tracking again after {:.2f} s", static_cast<double>(now_ns - lost_since_ns_) * 1e-9));
  }
  status_ = OdometryStatus::kTracking;
  last_tracked_pair_ns_ = output.t_ns;
  report_.time_offset_s = options_.vio.camera_time_offset_s + output.time_offset_correction_s;
  propagator_.reset(output.t_ns, mapped(*T_map_vio_, output.state));
}

void VioOdometry::registerWorld(const vio::NavState& state_vio, std::int64_t t_ns) {
  const std::optional<vio::PropagatedState> dead_reckoned = propagator_.stateAt(t_ns);
  const vio::NavState& map_state = dead_reckoned->state;  // set since construction
  const double yaw_rad = common::yawOf(map_state.q_world_body) - common::yawOf(state_vio.q_world_body);
  Eigen::Isometry3d T_map_vio = Eigen::Isometry3d::Identity();
  T_map_vio.linear() = common::yawQuaternion(yaw_rad).toRotationMatrix();
  T_map_vio.translation() = map_state.p_world_body - T_map_vio.linear() * state_vio.p_world_body;
  T_map_vio_ = T_map_vio;
}

void VioOdometry::emit(std::int64_t t_ns, const std::string& kind, const std::string& detail) {
  events_.push_back({t_ns, kind, detail});
}

bool VioOdometry::restart(std::int64_t t_ns) {
  // What is in flight belongs to the estimator that is gone.
  for (Pending& pending : pending_) pending.result.wait();
  pending_.clear();
  worker_.submit([this] { vio_.restart(); });
  ++report_.restarts;
  if (status_ != OdometryStatus::kLost) lost_since_ns_ = t_ns;
  status_ = OdometryStatus::kLost;
  reregister_ = T_map_vio_.has_value();
  emit(t_ns, "vio_restart", "the estimator restarted from nothing; holding on the IMU-propagated state");
  return true;
}

std::vector<OdometryEvent> VioOdometry::takeEvents() { return std::exchange(events_, {}); }

}  // namespace quadtrack::system
