#pragma once
// The target's extended Kalman filter of paper section III-A: CTRV state of eq. (1)-(2)
// (see ctrv_model.hpp), measurement z = [px, py, θ] in world ENU from the tag detection
// (linear H), correction of eq. (3) with a χ² (3 dof) gate against outliers, Joseph-form
// covariance update, and a small track life cycle (tentative, tracking, lost).

#include <cstdint>
#include <optional>
#include <string>

#include <Eigen/Core>

#include "target/ctrv_model.hpp"

namespace quadtrack::target {

/// How the filter builds its first estimate.
enum class EkfInitialisation {
  /// From the first detection, with v = θ̇ = 0 and the prior standard deviations below.
  kPriorZeroSpeed,
  /// From the first two detections: v from the chord between them, θ̇ from the heading change.
  kTwoDetections,
};

/// Stable lower-case name ("prior_zero_speed", "two_detections").
const char* toString(EkfInitialisation mode);

/// Options of TargetEkf.
struct TargetEkfOptions {
  CtrvNoise process_noise;                 ///< q_a, q_alpha of the white accelerations
  double sigma_px = 0.03;                  ///< measurement std of px, m
  double sigma_py = 0.03;                  ///< measurement std of py, m
  double sigma_theta = 0.05;               ///< measurement std of the heading, rad
  double gate_probability = 0.99;          ///< χ²(3) probability mass a correct z falls within
  double lost_timeout_s = 1.0;             ///< no accepted detection for longer: kLost
  double initial_sigma_v = 0.5;            ///< prior std of v at initialisation, m/s
  double initial_sigma_theta_dot = 0.5;    ///< prior std of θ̇ at initialisation, rad/s
  double max_propagation_step_s = 0.1;     ///< longest sub-step of a propagation, s
  EkfInitialisation initialisation = EkfInitialisation::kPriorZeroSpeed;

  /// False, with a message naming the option, when a value is out of range.
  bool isValid(std::string* error) const;
};

/// Outcome of TargetEkf::update.
enum class UpdateStatus {
  kInitialised,          ///< the detection (re)started the track
  kAccepted,             ///< the detection passed the gate and corrected the state (eq. 3)
  kRejectedOutlier,      ///< NIS above the gate; the state is only propagated
  kRejectedOutOfOrder,   ///< older than the filter's time; nothing changed
  kRejectedDuplicate,    ///< same time stamp as the previous detection; nothing changed
  kInvalid,              ///< non-finite measurement; nothing changed
  kInvalidOptions,       ///< see TargetEkfOptions::isValid; the filter does nothing
  kNumericalReset,       ///< a non-finite value appeared: the filter was reset
};

/// Stable lower-case name of an update status ("initialised", "accepted", ...).
const char* toString(UpdateStatus status);

/// Outcome of TargetEkf::propagateTo.
enum class PropagateStatus {
  kPropagated,
  kUninitialised,        ///< no track yet: nothing to propagate
  kRejectedOutOfOrder,   ///< older than the filter's time; nothing changed
  kInvalidOptions,
  kNumericalReset,       ///< a non-finite value appeared: the filter was reset
};

/// Stable lower-case name of a propagation status.
const char* toString(PropagateStatus status);

/// Life cycle of the track.
enum class TrackStatus {
  kUninitialised,  ///< no detection yet (or after a reset)
  kTentative,      ///< one detection: waiting for a consistent second one
  kTracking,       ///< confirmed, and a detection was accepted within lost_timeout_s
  kLost,           ///< no accepted detection within lost_timeout_s; the covariance keeps growing
};

/// Stable lower-case name of a track status.
const char* toString(TrackStatus status);

/// Counts of what update() did with the detections given to it.
struct TargetEkfCounters {
  int initialisations = 0;     ///< detections that (re)started the track (kInitialised)
  int accepted = 0;            ///< detections that corrected the state (kAccepted)
  int rejected_outliers = 0;   ///< gated out on a confirmed track (kRejectedOutlier)
  int rejected_out_of_order = 0;
  int rejected_duplicates = 0;
  int rejected_invalid = 0;
  int numerical_resets = 0;
};

/// x of the χ²(3) distribution with P(χ² ≤ x) = probability, for probability in (0, 1)
/// (by bisection on the closed-form CDF; 11.345 at 0.99).
double chiSquare3Quantile(double probability);

/// EKF over the CTRV state; time stamps are int64 nanoseconds and must not decrease.
class TargetEkf {
 public:
  /// Invalid options (see optionsError()) make every call return kInvalidOptions.
  explicit TargetEkf(TargetEkfOptions options = {});

  /// Propagates to t_ns and corrects with the detection z_world = [px, py, θ] (eq. 3).
  UpdateStatus update(int64_t t_ns, const Eigen::Vector3d& z_world);
  /// Propagates the state to t_ns without a detection (a missed detection).
  PropagateStatus propagateTo(int64_t t_ns);
  /// Forgets the track (kUninitialised); the counters are kept.
  void reset();

  /// Where the track is in its life cycle.
  TrackStatus trackStatus() const { return track_status_; }
  /// Mean [px, py, v, θ, θ̇] at stateTimeNs() (zero before the first detection).
  const CtrvState& state() const { return x_; }
  /// The target's position [px, py] of state(), m, in the world's xy plane.
  Eigen::Vector2d positionXy() const { return {x_[ctrv::kPx], x_[ctrv::kPy]}; }
  /// The target's heading θ of state(), rad.
  double headingRad() const { return x_[ctrv::kTheta]; }
  /// The target's speed v of state(), m/s.
  double speedMps() const { return x_[ctrv::kV]; }
  /// Covariance of state() (zero before the first detection).
  const CtrvMatrix& covariance() const { return P_; }
  /// Time of state(), ns.
  int64_t stateTimeNs() const { return t_state_ns_; }
  /// Time of the last accepted or initialising detection, ns.
  int64_t lastAcceptedTimeNs() const { return t_accepted_ns_; }
  /// Normalised innovation squared of the last gated detection (accepted or not).
  std::optional<double> lastNis() const { return last_nis_; }
  /// The gate on the NIS: chiSquare3Quantile(gate_probability).
  double gateThreshold() const { return gate_threshold_; }
  /// What update() has done so far (kept across reset()).
  const TargetEkfCounters& counters() const { return counters_; }
  /// The options the filter was built with.
  const TargetEkfOptions& options() const { return options_; }
  /// Why the options are invalid ("" when they are valid).
  const std::string& optionsError() const { return options_error_; }

 private:
  /// Measurement noise R = diag(σpx², σpy², σθ²).
  Eigen::Matrix3d measurementCovariance() const;
  /// Propagates mean and covariance to t_ns ≥ t_state_ns_ and updates the lost status.
  void propagateInternal(int64_t t_ns);
  /// Starts a tentative track from one detection with the zero-speed prior.
  void initialiseFromOne(int64_t t_ns, const Eigen::Vector3d& z_world);
  /// Confirms the track from the tentative detection and this one (kTwoDetections).
  void initialiseFromTwo(int64_t t_ns, const Eigen::Vector3d& z_world);
  /// Innovation y = z - h(x) (heading wrapped), its covariance S and NIS = yᵀ S⁻¹ y.
  struct Innovation {
    Eigen::Vector3d y = Eigen::Vector3d::Zero();
    Eigen::Matrix3d S = Eigen::Matrix3d::Identity();
    double nis = 0.0;
    bool valid = false;  ///< false when S is not finite positive definite; nis may be +∞
  };
  /// The innovation of z_world against the current state; sets last_nis_.
  Innovation innovation(const Eigen::Vector3d& z_world);
  /// The correction of eq. (3) with the Joseph-form covariance update.
  void correct(const Innovation& innovation);
  /// Handles a finite, in-order detection on an existing track.
  UpdateStatus updateTrack(int64_t t_ns, const Eigen::Vector3d& z_world);
  /// Resets and counts when state or covariance is no longer finite.
  bool resetIfNotFinite();

  TargetEkfOptions options_;
  std::string options_error_;
  double gate_threshold_ = 0.0;
  TrackStatus track_status_ = TrackStatus::kUninitialised;
  CtrvState x_ = CtrvState::Zero();
  CtrvMatrix P_ = CtrvMatrix::Zero();
  int64_t t_state_ns_ = 0;
  int64_t t_accepted_ns_ = 0;
  int64_t t_last_detection_ns_ = 0;
  Eigen::Vector3d z_tentative_world_ = Eigen::Vector3d::Zero();  ///< for kTwoDetections
  std::optional<double> last_nis_;
  TargetEkfCounters counters_;
};

}  // namespace quadtrack::target
