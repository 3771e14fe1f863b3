#pragma once
// IMU preintegration between two keyframes on SO(3) (Forster et al., "On-Manifold
// Preintegration for Real-Time Visual-Inertial Odometry", T-RO 2017), with midpoint
// integration of the samples, first-order bias Jacobians, covariance propagation and
// re-integration about a new bias; and the inertial residual of the paper's eq. (6).
//
// The 15-dimensional error state, residual and covariance are ordered as eq. (6):
// [δp (0), δφ (3), δv (6), δb_g (9), δb_a (12)], with the rotation error on the right,
// ΔR_true = ΔR · Exp(δφ).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "common/imu_sample.hpp"

namespace quadtrack::vio {

struct EurocImu;

/// Index of each block of the 15-dimensional error state and residual.
enum ImuStateBlock : int { kPosition = 0, kRotation = 3, kVelocity = 6, kGyroBias = 9, kAccelBias = 12 };

using Matrix15d = Eigen::Matrix<double, 15, 15>;
using Vector15d = Eigen::Matrix<double, 15, 1>;

/// Continuous-time noise of the IMU (Kalibr's densities, as in imu0/sensor.yaml).
struct ImuNoise {
  double gyroscope_noise_density = 1.6968e-4;      ///< rad/s/√Hz
  double accelerometer_noise_density = 2.0e-3;     ///< m/s²/√Hz
  double gyroscope_random_walk = 1.9393e-5;        ///< rad/s²/√Hz
  double accelerometer_random_walk = 3.0e-3;       ///< m/s³/√Hz
  /// Consecutive readings farther apart than this are a gap (lost readings), s: the motion
  /// inside it is not measured, and the interpolated step's mean rate and specific force
  /// are uncertain by α·dt/2 and j·dt/2 besides the white noise, for an angular
  /// acceleration α and a jerk j of the manoeuvres the vehicle flies. Over the 0.3 s gap
  /// of issue 23 that is 5° of rotation and 7 cm of position (1σ), so that the window's
  /// landmarks, not the interpolation, decide the motion there.
  double gap_interval_s = 0.025;
  double gap_angular_acceleration_rad_s2 = 2.0;
  double gap_jerk_m_s3 = 10.0;

  /// False, with the reason, for a density that is negative or not finite.
  bool isValid(std::string* error) const;
  /// The densities of a EuRoC imu0/sensor.yaml.
  static ImuNoise fromEuroc(const EurocImu& imu);
};

/// Gyroscope and accelerometer biases, in the IMU frame.
struct ImuBias {
  Eigen::Vector3d gyroscope = Eigen::Vector3d::Zero();      ///< rad/s
  Eigen::Vector3d accelerometer = Eigen::Vector3d::Zero();  ///< m/s²
};

/// The state x_i of eq. (4): the IMU (body) pose and velocity in the world frame, and biases.
struct NavState {
  Eigen::Vector3d p_world_body = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q_world_body = Eigen::Quaterniond::Identity();
  Eigen::Vector3d v_world = Eigen::Vector3d::Zero();
  ImuBias bias;
};

/// The preintegrated measurement ΔR, Δv, Δp of the samples between two times, about a fixed
/// linearisation bias, with its covariance and its first-order Jacobians with respect to the
/// bias. The samples are kept so that it can be re-integrated about a new bias.
class ImuPreintegration {
 public:
  /// Starts at `first` (the sample at the first keyframe's time) about `linearisation_bias`.
  ImuPreintegration(const common::ImuSample& first, const ImuBias& linearisation_bias, const ImuNoise& noise);

  /// Integrates from the last sample to `next` (midpoint rule). False, leaving the
  /// preintegration unchanged, when `next` is not later or holds a non-finite value.
  /// `reading_spacing_s`: the time between the real readings around this step, when `next`
  /// or the last sample was interpolated inside a gap (ImuNoise::gap_interval_s); at least
  /// the step itself.
  bool add(const common::ImuSample& next, double reading_spacing_s = 0.0);

  /// Re-integrates every sample about `bias`, which becomes the linearisation bias.
  void repropagate(const ImuBias& bias);
  /// True when `bias` is so far from the linearisation bias that the first-order correction
  /// is no longer accurate (either bias beyond its threshold, as in VINS-Fusion).
  bool needsRepropagation(const ImuBias& bias, double gyroscope_threshold_rad_s = 0.01,
                          double accelerometer_threshold_m_s2 = 0.1) const;

  /// Integrated time Δt (s).
  double deltaTime() const { return delta_time_s_; }
  /// Times of the first and last samples.
  std::int64_t startTimeNs() const { return samples_.front().t_ns; }
  std::int64_t endTimeNs() const { return samples_.back().t_ns; }
  /// Number of integrated intervals.
  std::size_t intervalCount() const { return samples_.size() - 1; }
  const ImuBias& linearisationBias() const { return linearisation_bias_; }
  const ImuNoise& noise() const { return noise_; }

  /// ΔR, Δv, Δp about the linearisation bias.
  const Eigen::Matrix3d& deltaRotation() const { return delta_R_; }
  const Eigen::Vector3d& deltaVelocity() const { return delta_v_; }
  const Eigen::Vector3d& deltaPosition() const { return delta_p_; }

  /// ΔR, Δv, Δp corrected to first order for `bias` (Forster eq. 44).
  Eigen::Matrix3d correctedDeltaRotation(const ImuBias& bias) const;
  Eigen::Vector3d correctedDeltaVelocity(const ImuBias& bias) const;
  Eigen::Vector3d correctedDeltaPosition(const ImuBias& bias) const;

  /// Covariance of the residual of eq. (6) (15 × 15, ordered as ImuStateBlock).
  const Matrix15d& covariance() const { return covariance_; }
  /// ∂[δp δφ δv]/∂[b_g b_a] (9 × 6), the bias Jacobians of the preintegrated deltas.
  const Eigen::Matrix<double, 9, 6>& biasJacobian() const { return bias_jacobian_; }

  /// The inertial residual of eq. (6) between states i and j for gravity g_world
  /// (m/s², e.g. (0, 0, −9.81)), with the deltas corrected for state i's bias.
  Vector15d residual(const NavState& state_i, const NavState& state_j, const Eigen::Vector3d& g_world) const;

 private:
  void integrateInterval(const common::ImuSample& from, const common::ImuSample& to, double reading_spacing_s);
  void reset();

  ImuNoise noise_;
  ImuBias linearisation_bias_;
  std::vector<common::ImuSample> samples_;
  std::vector<double> reading_spacings_s_;  ///< of each interval, s (see add)
  double delta_time_s_ = 0.0;
  Eigen::Matrix3d delta_R_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d delta_v_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d delta_p_ = Eigen::Vector3d::Zero();
  Matrix15d covariance_ = Matrix15d::Zero();
  Eigen::Matrix<double, 9, 6> bias_jacobian_ = Eigen::Matrix<double, 9, 6>::Zero();
};

/// The sample at t_ns by linear interpolation between a and b (a.t_ns <= t_ns <= b.t_ns).
common::ImuSample interpolateImu(const common::ImuSample& a, const common::ImuSample& b, std::int64_t t_ns);

/// Preintegrates the time-sorted `samples` from t0_ns to t1_ns, interpolating a sample at
/// each end; nullopt when the samples do not cover [t0_ns, t1_ns], t1_ns <= t0_ns, or a
/// sample is not finite.
std::optional<ImuPreintegration> preintegrate(const std::vector<common::ImuSample>& samples, std::int64_t t0_ns,
                                              std::int64_t t1_ns, const ImuBias& bias, const ImuNoise& noise);

}  // namespace quadtrack::vio
