#pragma once
// Where the loop's idea of the UAV's state comes from (design: the Odometry interface). The
// loop tells a source the simulator's true state at the start of each control step and asks
// it for the estimate the controller, the planner and the tag measurement use; the metrics
// always use the truth. Two sources today: the truth itself, and the truth with white noise
// and a drifting bias (as a visual-inertial estimate drifts).

#include <cstdint>
#include <memory>
#include <random>
#include <string>

#include <Eigen/Core>

#include "control/flat_reference.hpp"
#include "sim/quadrotor.hpp"

namespace quadtrack::system {

/// A source of the UAV's state estimate.
class Odometry {
 public:
  virtual ~Odometry() = default;
  /// The simulator's true state at the start of the control step at t_ns (steps come in
  /// order, one control period apart).
  virtual void observeTruth(std::int64_t t_ns, const sim::QuadrotorState& truth) = 0;
  /// The estimate for the last observed step.
  virtual control::VehicleState estimate() const = 0;
};

/// The simulator's state, exactly.
class TruthOdometry final : public Odometry {
 public:
  void observeTruth(std::int64_t t_ns, const sim::QuadrotorState& truth) override;
  control::VehicleState estimate() const override { return estimate_; }

 private:
  control::VehicleState estimate_;
};

/// The noise of NoisyTruthOdometry, per axis.
struct NoisyTruthOptions {
  double position_noise_m = 0.0;        ///< white noise on the position, drawn every step
  double velocity_noise_m_s = 0.0;      ///< white noise on the velocity, drawn every step
  double drift_m_per_sqrt_s = 0.0;      ///< a position bias walking at this rate
  double step_s = 0.01;                 ///< the control period the bias walks by

  /// Whether every noise is zero (the source then equals the truth).
  bool exact() const { return position_noise_m == 0.0 && velocity_noise_m_s == 0.0 && drift_m_per_sqrt_s == 0.0; }
  /// False, with a message naming the option, for a negative or non-finite value.
  bool isValid(std::string* error) const;
};

/// The truth plus white noise on position and velocity and a random-walk position bias;
/// attitude and body rates exact. Deterministic for a given seed.
class NoisyTruthOdometry final : public Odometry {
 public:
  NoisyTruthOdometry(const NoisyTruthOptions& options, std::uint64_t seed);
  void observeTruth(std::int64_t t_ns, const sim::QuadrotorState& truth) override;
  control::VehicleState estimate() const override;

  /// The drifting bias of the position now, m.
  const Eigen::Vector3d& bias() const { return bias_m_; }

 private:
  NoisyTruthOptions options_;
  std::mt19937_64 rng_;
  sim::QuadrotorState truth_;
  Eigen::Vector3d bias_m_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d white_p_m_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d white_v_m_s_ = Eigen::Vector3d::Zero();
};

/// The truth when every noise is zero, the noisy truth otherwise.
std::unique_ptr<Odometry> makeTruthOdometry(const NoisyTruthOptions& options, std::uint64_t seed);

}  // namespace quadtrack::system
