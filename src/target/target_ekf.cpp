#include "target/target_ekf.hpp"

#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

#include <Eigen/Cholesky>

#include "common/angles.hpp"
#include "common/validation.hpp"

namespace quadtrack::target {
namespace {

// Rows of the state that eq. (3)'s observation picks: h(x) = [px, py, θ], so H is a selection.
constexpr std::array<Eigen::Index, 3> kObservedRows = {ctrv::kPx, ctrv::kPy, ctrv::kTheta};

bool positiveFinite(double value) { return std::isfinite(value) && value > 0.0; }

// χ²(3) CDF in closed form: P(x) = erf(√(x/2)) - √(2x/π)·e^(-x/2).
double chiSquare3Cdf(double x) {
  if (x <= 0.0) return 0.0;
  return std::erf(std::sqrt(0.5 * x)) - std::sqrt(2.0 * x / std::numbers::pi) * std::exp(-0.5 * x);
}

// The H P Hᵀ block of the covariance (rows and columns px, py, θ).
Eigen::Matrix3d observedBlock(const CtrvMatrix& P) {
  Eigen::Matrix3d block;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) block(i, j) = P(kObservedRows[i], kObservedRows[j]);
  }
  return block;
}

// P Hᵀ: the columns px, py, θ of the covariance.
Eigen::Matrix<double, 5, 3> observedColumns(const CtrvMatrix& P) {
  Eigen::Matrix<double, 5, 3> columns;
  for (int j = 0; j < 3; ++j) columns.col(j) = P.col(kObservedRows[j]);
  return columns;
}

Eigen::Matrix<double, 3, 5> observationMatrix() {
  Eigen::Matrix<double, 3, 5> H = Eigen::Matrix<double, 3, 5>::Zero();
  for (int i = 0; i < 3; ++i) H(i, kObservedRows[i]) = 1.0;
  return H;
}

double nanosecondsToSeconds(int64_t t_ns) { return static_cast<double>(t_ns) * 1e-9; }

}  // namespace

const char* toString(EkfInitialisation mode) {
  switch (mode) {
    case EkfInitialisation::kPriorZeroSpeed: return "prior_zero_speed";
    case EkfInitialisation::kTwoDetections: return "two_detections";
  }
  return "unknown";
}

const char* toString(UpdateStatus status) {
  switch (status) {
    case UpdateStatus::kInitialised: return "initialised";
    case UpdateStatus::kAccepted: return "accepted";
    case UpdateStatus::kRejectedOutlier: return "rejected_outlier";
    case UpdateStatus::kRejectedOutOfOrder: return "rejected_out_of_order";
    case UpdateStatus::kRejectedDuplicate: return "rejected_duplicate";
    case UpdateStatus::kInvalid: return "invalid";
    case UpdateStatus::kInvalidOptions: return "invalid_options";
    case UpdateStatus::kNumericalReset: return "numerical_reset";
  }
  return "unknown";
}

const char* toString(PropagateStatus status) {
  switch (status) {
    case PropagateStatus::kPropagated: return "propagated";
    case PropagateStatus::kUninitialised: return "uninitialised";
    case PropagateStatus::kRejectedOutOfOrder: return "rejected_out_of_order";
    case PropagateStatus::kInvalidOptions: return "invalid_options";
    case PropagateStatus::kNumericalReset: return "numerical_reset";
  }
  return "unknown";
}

const char* toString(TrackStatus status) {
  switch (status) {
    case TrackStatus::kUninitialised: return "uninitialised";
    case TrackStatus::kTentative: return "tentative";
    case TrackStatus::kTracking: return "tracking";
    case TrackStatus::kLost: return "lost";
  }
  return "unknown";
}

bool TargetEkfOptions::isValid(std::string* error) const {
  if (!process_noise.isValid(error)) return false;
  if (!positiveFinite(sigma_px)) return common::reportInvalid(error, "sigma_px must be finite and > 0");
  if (!positiveFinite(sigma_py)) return common::reportInvalid(error, "sigma_py must be finite and > 0");
  if (!positiveFinite(sigma_theta)) return common::reportInvalid(error, "sigma_theta must be finite and > 0");
  if (!(gate_probability > 0.0 && gate_probability < 1.0)) {
    return common::reportInvalid(error, "gate_probability must be in (0, 1)");
  }
  if (!positiveFinite(lost_timeout_s)) return common::reportInvalid(error, "lost_timeout_s must be finite and > 0");
  if (!positiveFinite(initial_sigma_v)) return common::reportInvalid(error, "initial_sigma_v must be finite and > 0");
  if (!positiveFinite(initial_sigma_theta_dot)) {
    return common::reportInvalid(error, "initial_sigma_theta_dot must be finite and > 0");
  }
  if (!positiveFinite(max_propagation_step_s)) {
    return common::reportInvalid(error, "max_propagation_step_s must be finite and > 0");
  }
  return true;
}

double chiSquare3Quantile(double probability) {
  if (!(probability > 0.0)) return 0.0;
  if (!(probability < 1.0)) return std::numeric_limits<double>::infinity();
  // The CDF is increasing; bracket, then bisect to the last bit.
  double lo = 0.0;
  double hi = 16.0;
  while (chiSquare3Cdf(hi) < probability && hi < 1e4) hi *= 2.0;
  for (int i = 0; i < 200 && hi - lo > 1e-14 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (chiSquare3Cdf(mid) < probability ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

TargetEkf::TargetEkf(TargetEkfOptions options) : options_(std::move(options)) {
  if (options_.isValid(&options_error_)) {
    options_error_.clear();
    gate_threshold_ = chiSquare3Quantile(options_.gate_probability);
  } else if (options_error_.empty()) {
    options_error_ = "invalid options";
  }
}

void TargetEkf::reset() {
  track_status_ = TrackStatus::kUninitialised;
  x_.setZero();
  P_.setZero();
  t_state_ns_ = 0;
  t_accepted_ns_ = 0;
  t_last_detection_ns_ = 0;
  z_tentative_world_.setZero();
  last_nis_.reset();
}

UpdateStatus TargetEkf::update(int64_t t_ns, const Eigen::Vector3d& z_world) {
  if (!options_error_.empty()) return UpdateStatus::kInvalidOptions;
  if (!z_world.allFinite()) {
    ++counters_.rejected_invalid;
    return UpdateStatus::kInvalid;
  }
  if (track_status_ == TrackStatus::kUninitialised) {
    t_last_detection_ns_ = t_ns;
    initialiseFromOne(t_ns, z_world);
    return UpdateStatus::kInitialised;
  }
  if (t_ns == t_last_detection_ns_) {
    ++counters_.rejected_duplicates;
    return UpdateStatus::kRejectedDuplicate;
  }
  if (t_ns < t_state_ns_) {
    ++counters_.rejected_out_of_order;
    return UpdateStatus::kRejectedOutOfOrder;
  }
  t_last_detection_ns_ = t_ns;
  return updateTrack(t_ns, z_world);
}

UpdateStatus TargetEkf::updateTrack(int64_t t_ns, const Eigen::Vector3d& z_world) {
  propagateInternal(t_ns);
  if (resetIfNotFinite()) return UpdateStatus::kNumericalReset;
  if (track_status_ == TrackStatus::kLost) {
    initialiseFromOne(t_ns, z_world);
    return UpdateStatus::kInitialised;
  }
  const Innovation innov = innovation(z_world);
  if (!innov.valid) {
    reset();
    ++counters_.numerical_resets;
    return UpdateStatus::kNumericalReset;
  }
  const bool inside_gate = innov.nis <= gate_threshold_;
  if (track_status_ == TrackStatus::kTentative) {
    // A tentative track confirmed by a detection consistent with it; otherwise one of the
    // two is wrong, and the newer one is the better bet to start again from.
    if (!inside_gate) {
      initialiseFromOne(t_ns, z_world);
      return UpdateStatus::kInitialised;
    }
    if (options_.initialisation == EkfInitialisation::kTwoDetections) {
      initialiseFromTwo(t_ns, z_world);
      return resetIfNotFinite() ? UpdateStatus::kNumericalReset : UpdateStatus::kInitialised;
    }
  } else if (!inside_gate) {
    ++counters_.rejected_outliers;
    return UpdateStatus::kRejectedOutlier;
  }
  correct(innov);
  if (resetIfNotFinite()) return UpdateStatus::kNumericalReset;
  track_status_ = TrackStatus::kTracking;
  t_accepted_ns_ = t_ns;
  ++counters_.accepted;
  return UpdateStatus::kAccepted;
}

PropagateStatus TargetEkf::propagateTo(int64_t t_ns) {
  if (!options_error_.empty()) return PropagateStatus::kInvalidOptions;
  if (track_status_ == TrackStatus::kUninitialised) return PropagateStatus::kUninitialised;
  if (t_ns < t_state_ns_) return PropagateStatus::kRejectedOutOfOrder;
  propagateInternal(t_ns);
  return resetIfNotFinite() ? PropagateStatus::kNumericalReset : PropagateStatus::kPropagated;
}

Eigen::Matrix3d TargetEkf::measurementCovariance() const {
  return Eigen::Vector3d(options_.sigma_px * options_.sigma_px, options_.sigma_py * options_.sigma_py,
                         options_.sigma_theta * options_.sigma_theta)
      .asDiagonal();
}

void TargetEkf::propagateInternal(int64_t t_ns) {
  const double dt_s = nanosecondsToSeconds(t_ns - t_state_ns_);
  propagateMeanAndCovariance(MotionModel::kCtrv, options_.process_noise, dt_s, options_.max_propagation_step_s, x_,
                             P_);
  t_state_ns_ = t_ns;
  const bool confirmed_or_tentative =
      track_status_ == TrackStatus::kTracking || track_status_ == TrackStatus::kTentative;
  if (confirmed_or_tentative && nanosecondsToSeconds(t_ns - t_accepted_ns_) > options_.lost_timeout_s) {
    track_status_ = TrackStatus::kLost;
  }
}

void TargetEkf::initialiseFromOne(int64_t t_ns, const Eigen::Vector3d& z_world) {
  // z gives position and heading; speed and turn rate start at 0 with a broad prior.
  x_ << z_world.x(), z_world.y(), 0.0, common::wrapAngle(z_world.z()), 0.0;
  const Eigen::Matrix<double, 5, 1> sigma(options_.sigma_px, options_.sigma_py, options_.initial_sigma_v,
                                          options_.sigma_theta, options_.initial_sigma_theta_dot);
  P_ = sigma.cwiseAbs2().asDiagonal();
  t_state_ns_ = t_ns;
  t_accepted_ns_ = t_ns;
  z_tentative_world_ = z_world;
  track_status_ = TrackStatus::kTentative;
  ++counters_.initialisations;
}

void TargetEkf::initialiseFromTwo(int64_t t_ns, const Eigen::Vector3d& z_world) {
  // Under eq. (2) the chord between two positions Δt apart has the direction φ = θ₁ + a/2
  // and the length v·Δt·sinc(a/2), a = θ̇·Δt the heading change. So
  //   θ̇ = a/Δt,  v = (p₂ - p₁)·e(φ) / (Δt·sinc(a/2)),  state at t₂ = [p₂, v, θ₂, θ̇],
  // whose covariance is J R₆ Jᵀ (J = ∂state/∂(z₁, z₂)), plus q·Δt/3 on v and θ̇: the chord
  // gives the mean of a random-walk rate over the interval, the state wants its end value.
  const Eigen::Vector3d& z1 = z_tentative_world_;
  const double dt_s = nanosecondsToSeconds(t_ns - t_accepted_ns_);
  const double a_rad = common::angleDifference(z_world.z(), z1.z());
  const double phi_rad = z1.z() + 0.5 * a_rad;
  const Eigen::Vector2d e_chord(std::cos(phi_rad), std::sin(phi_rad));
  const Eigen::Vector2d e_normal(-e_chord.y(), e_chord.x());
  const Eigen::Vector2d chord_m = z_world.head<2>() - z1.head<2>();
  const Eigen::Vector2d sinc = sincAndDerivative(0.5 * a_rad);  // sinc(a/2), d/d(a/2)
  const double v = chord_m.dot(e_chord) / (dt_s * sinc[0]);
  // ∂v/∂θ₁ and ∂v/∂θ₂: φ moves by half of either heading, sinc(a/2) by ∓ half of its slope.
  const double dv_dphi = chord_m.dot(e_normal) / (dt_s * sinc[0]);
  const double dv_da = -v * 0.5 * sinc[1] / sinc[0];

  x_ << z_world.x(), z_world.y(), v, common::wrapAngle(z_world.z()), a_rad / dt_s;
  Eigen::Matrix<double, 5, 6> J = Eigen::Matrix<double, 5, 6>::Zero();  // columns z₁ then z₂
  J(ctrv::kPx, 3) = 1.0;
  J(ctrv::kPy, 4) = 1.0;
  J.block<1, 2>(ctrv::kV, 0) = -e_chord.transpose() / (dt_s * sinc[0]);
  J.block<1, 2>(ctrv::kV, 3) = e_chord.transpose() / (dt_s * sinc[0]);
  J(ctrv::kV, 2) = 0.5 * dv_dphi - dv_da;
  J(ctrv::kV, 5) = 0.5 * dv_dphi + dv_da;
  J(ctrv::kTheta, 5) = 1.0;
  J(ctrv::kThetaDot, 2) = -1.0 / dt_s;
  J(ctrv::kThetaDot, 5) = 1.0 / dt_s;
  Eigen::Matrix<double, 6, 6> R6 = Eigen::Matrix<double, 6, 6>::Zero();
  R6.topLeftCorner<3, 3>() = measurementCovariance();
  R6.bottomRightCorner<3, 3>() = measurementCovariance();
  P_ = J * R6 * J.transpose();
  P_(ctrv::kV, ctrv::kV) += options_.process_noise.q_a * dt_s / 3.0;
  P_(ctrv::kThetaDot, ctrv::kThetaDot) += options_.process_noise.q_alpha * dt_s / 3.0;
  P_ = 0.5 * (P_ + P_.transpose()).eval();
  t_state_ns_ = t_ns;
  t_accepted_ns_ = t_ns;
  track_status_ = TrackStatus::kTracking;
  ++counters_.initialisations;
}

TargetEkf::Innovation TargetEkf::innovation(const Eigen::Vector3d& z_world) {
  Innovation innov;
  innov.y << z_world.x() - x_[ctrv::kPx], z_world.y() - x_[ctrv::kPy],
      common::angleDifference(z_world.z(), x_[ctrv::kTheta]);  // the short way round the circle
  innov.S = observedBlock(P_) + measurementCovariance();
  const Eigen::LLT<Eigen::Matrix3d> llt(innov.S);
  if (llt.info() != Eigen::Success || !innov.S.allFinite()) return innov;
  // A finite but absurd detection may overflow the NIS: that is an outlier, not a failure.
  innov.nis = innov.y.dot(llt.solve(innov.y));
  if (std::isnan(innov.nis)) innov.nis = std::numeric_limits<double>::infinity();
  innov.valid = true;
  last_nis_ = innov.nis;
  return innov;
}

void TargetEkf::correct(const Innovation& innov) {
  // eq. (3): x ← x + K y with K = P Hᵀ S⁻¹; Joseph form (I - KH) P (I - KH)ᵀ + K R Kᵀ keeps P
  // symmetric positive semidefinite under rounding, which P - K H P does not guarantee.
  const Eigen::LLT<Eigen::Matrix3d> llt(innov.S);
  const Eigen::Matrix<double, 5, 3> K = llt.solve(observedColumns(P_).transpose()).transpose();
  x_ += K * innov.y;
  x_[ctrv::kTheta] = common::wrapAngle(x_[ctrv::kTheta]);
  const CtrvMatrix I_KH = CtrvMatrix::Identity() - K * observationMatrix();
  P_ = I_KH * P_ * I_KH.transpose() + K * measurementCovariance() * K.transpose();
  P_ = 0.5 * (P_ + P_.transpose()).eval();
}

bool TargetEkf::resetIfNotFinite() {
  if (x_.allFinite() && P_.allFinite()) return false;
  reset();
  ++counters_.numerical_resets;
  return true;
}

}  // namespace quadtrack::target
