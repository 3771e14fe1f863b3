#pragma once
// Prediction of the target's future path from the EKF's estimate, for the planner's horizon
// (paper section III-A feeding III-C/D): the mean propagated by the motion model (eq. 2 for
// CTRV) and the covariance by P ← F P Fᵀ + Q at each step.

#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "target/ctrv_model.hpp"
#include "target/target_ekf.hpp"

namespace quadtrack::target {

/// Options of predictTarget.
struct TargetPredictionOptions {
  double horizon_s = 3.0;                 ///< length of the prediction, s
  double dt_s = 0.1;                      ///< sample spacing, s (the last one may be shorter)
  MotionModel model = MotionModel::kCtrv;
  /// e-folding times of the turn rate and the speed along the prediction, s (infinity: the
  /// model's constant ones). A target unseen for a while has rarely kept turning: CTRV's
  /// circle is a poor guess beyond a fraction of a turn, so the loop predicts a lost target
  /// with both decaying (each step starts with θ̇ and v scaled by exp(−dt/decay)).
  double turn_rate_decay_s = std::numeric_limits<double>::infinity();
  double speed_decay_s = std::numeric_limits<double>::infinity();

  /// False, with a message naming the option, unless 0 < dt_s ≤ horizon_s (finite), the
  /// prediction has at most 100000 samples and the decay times are > 0.
  bool isValid(std::string* error) const;
};

/// Outcome of predictTarget.
enum class PredictionStatus {
  kOk,
  kInvalidInput,    ///< see TargetPredictionOptions::isValid
  kNoTrack,         ///< the filter has no estimate (kUninitialised)
  kNumericalError,  ///< the propagation produced a non-finite value
};

/// Stable lower-case name of a prediction status ("ok", ...).
const char* toString(PredictionStatus status);

/// The predicted path, sampled from the filter's time (first sample) to the horizon.
struct TargetPrediction {
  PredictionStatus status = PredictionStatus::kInvalidInput;
  std::string message;
  TrackStatus track_status = TrackStatus::kUninitialised;  ///< of the filter predicted from
  std::vector<double> times_s;                             ///< absolute times, s
  std::vector<Eigen::Vector2d> p_world_xy;                 ///< predicted position, world, m
  std::vector<Eigen::Vector2d> v_world_xy;                 ///< predicted velocity, world, m/s
  std::vector<Eigen::Matrix2d> position_covariance;        ///< of p_world_xy, m²

  /// True when the samples are valid.
  bool ok() const { return status == PredictionStatus::kOk; }
  /// Sample k's standard deviation along its most uncertain direction (the square root of
  /// the covariance's larger eigenvalue), m; k must be a sample.
  double largestSigma(std::size_t k) const;
};

/// Predicts from the filter's current estimate (call TargetEkf::propagateTo(now) first to
/// start at now); uses the filter's process noise and sub-step length.
TargetPrediction predictTarget(const TargetEkf& ekf, const TargetPredictionOptions& options = {});

}  // namespace quadtrack::target
