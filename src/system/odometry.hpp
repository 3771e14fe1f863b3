#pragma once
// Where the loop's idea of the UAV's state comes from (design: the Odometry interface). The
// loop moves a source to each control step and asks it for the estimate the controller, the
// planner and the tag measurement use; the metrics always use the truth. The truth sources
// read the simulator's state (the truth itself, and the truth with white noise and a
// drifting bias, as a visual-inertial estimate drifts); the VIO (vio_odometry.hpp) is fed
// the IMU readings and the stereo pairs instead.

#include <cstdint>
#include <optional>
#include <memory>
#include <random>
#include <string>

#include <Eigen/Core>

#include <vector>

#include "common/gray_image.hpp"
#include "common/imu_sample.hpp"
#include "control/flat_reference.hpp"
#include "sim/quadrotor.hpp"

namespace quadtrack::system {

/// Whether a source's estimate can be flown on.
enum class OdometryStatus {
  kInitialising,  ///< not yet estimating: the estimate is dead reckoning from the known start
  kTracking,      ///< estimating
  kLost,          ///< failed (e.g. the VIO reset): the estimate is dead reckoning since the last good one
};

/// Stable lower-case name ("initialising", "tracking", "lost").
const char* toString(OdometryStatus status);

/// Something a source reports (`events.csv`), e.g. "vio_initialised", "vio_reset".
struct OdometryEvent {
  std::int64_t t_ns = 0;  ///< when the loop learns of it
  std::string kind;
  std::string detail;
};

/// A source of the UAV's state estimate.
class Odometry {
 public:
  virtual ~Odometry() = default;
  /// Moves the source to the control step at t_ns (steps come in order, one control period
  /// apart). `truth` is the simulator's state there: only the truth sources read it.
  virtual void advance(std::int64_t t_ns, const sim::QuadrotorState& truth) = 0;
  /// The estimate at the last step.
  virtual control::VehicleState estimate() const = 0;
  /// The estimate at t_ns of the sensors' (the IMU's) clock, between steps (after the last
  /// VIO frame, up to the newest IMU reading), for outputs at the IMU's rate; nullopt where the source cannot tell (the truth sources
  /// move only at steps).
  virtual std::optional<control::VehicleState> estimateAt(std::int64_t /*t_ns*/) const { return std::nullopt; }
  /// Whether the estimate can be flown on; the truth sources are always tracking.
  virtual OdometryStatus status() const { return OdometryStatus::kTracking; }
  /// Whether the source reads the IMU and the stereo pair (the loop simulates them only then).
  virtual bool usesSensors() const { return false; }
  /// An IMU reading (in time order, interleaved with the steps as the clock runs).
  virtual void addImu(const common::ImuSample& /*sample*/) {}
  /// The stereo pair (left, right) stamped stamp_ns by the cameras: its exposure's middle
  /// plus the rig's camera-IMU time offset, given once the IMU has reached the exposure.
  virtual void addStereoPair(std::int64_t /*stamp_ns*/, common::GrayImage /*left*/, common::GrayImage /*right*/) {}
  /// The events since the last call, oldest first.
  virtual std::vector<OdometryEvent> takeEvents() { return {}; }
  /// Restarts the estimator from nothing at t_ns of the sensors' clock (an injected fault,
  /// or a watchdog): it is lost until it initialises again. False where there is nothing
  /// to restart (the truth sources).
  virtual bool restart(std::int64_t /*t_ns*/) { return false; }
};

/// The simulator's state, exactly.
class TruthOdometry final : public Odometry {
 public:
  void advance(std::int64_t t_ns, const sim::QuadrotorState& truth) override;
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
  void advance(std::int64_t t_ns, const sim::QuadrotorState& truth) override;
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
