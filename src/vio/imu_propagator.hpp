#pragma once
// The IMU-rate odometry between two estimates of the VIO (as VINS-Fusion publishes it): the
// last estimated state is dead-reckoned forward with the bias-corrected IMU readings that
// came after it, by the midpoint rule of the preintegration,
//   R_{k+1} = R_k Exp(ω̄ Δt),  ā = ½ (R_k (a_k − b_a) + R_{k+1} (a_{k+1} − b_a)) + g,
//   p_{k+1} = p_k + v_k Δt + ½ ā Δt²,  v_{k+1} = v_k + ā Δt,  ω̄ = ½ (ω_k + ω_{k+1}) − b_g,
// and held (constant velocity and rate) from the last reading to the requested time. When a
// newer estimate arrives for an earlier time, the readings after it are replayed.

#include <cstdint>
#include <deque>
#include <optional>

#include <Eigen/Core>

#include "common/imu_sample.hpp"
#include "vio/imu_preintegration.hpp"

namespace quadtrack::vio {

/// A NavState at a time, with the body rate the IMU measured there (bias removed).
struct PropagatedState {
  std::int64_t t_ns = 0;
  NavState state;
  Eigen::Vector3d omega_body = Eigen::Vector3d::Zero();  ///< rad/s, body (= IMU) axes
};

/// Dead reckoning from the latest estimate with the IMU readings after it. Not thread-safe.
class ImuPropagator {
 public:
  /// gravity_m_s2: |g| along −z of the world (the estimator's convention).
  explicit ImuPropagator(double gravity_m_s2 = 9.81) : gravity_world_(0.0, 0.0, -gravity_m_s2) {}

  /// Appends a reading; false (and ignored) when not after the previous one or not finite.
  bool addImu(const common::ImuSample& sample);
  /// Restarts the propagation from `state` at t_ns (an estimate, or a known initial state);
  /// the readings from t_ns on are replayed, older ones dropped.
  void reset(std::int64_t t_ns, const NavState& state);
  /// Whether a state has been set.
  bool hasState() const { return origin_.has_value(); }
  /// The state propagated to t_ns: through the readings up to t_ns, then held at constant
  /// velocity and rate; times before the origin return the origin. nullopt before the
  /// first reset().
  std::optional<PropagatedState> stateAt(std::int64_t t_ns) const;

 private:
  /// One midpoint step from `from` (where the IMU read `at_from`) to the reading `next`.
  PropagatedState integrate(const PropagatedState& from, const common::ImuSample& at_from,
                            const common::ImuSample& next) const;
  /// The IMU at the origin's time (origin and at least one reading present).
  common::ImuSample readingAtOrigin() const;
  /// Advances the head through every reading after it.
  void advanceHead();

  Eigen::Vector3d gravity_world_;
  std::deque<common::ImuSample> imu_;  ///< the last reading at or before the origin, and all after
  std::optional<PropagatedState> origin_;
  PropagatedState head_;            ///< the origin propagated through every reading so far
  common::ImuSample head_reading_;  ///< the IMU at head_'s time (interpolated at the origin)
  bool head_reading_valid_ = false; ///< false until a reading at or after the origin came
  std::size_t head_index_ = 0;      ///< readings imu_[0, head_index_) are behind the head
};

}  // namespace quadtrack::vio
