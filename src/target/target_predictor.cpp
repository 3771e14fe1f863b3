#include "target/target_predictor.hpp"

#include <algorithm>
#include <cmath>

#include "common/validation.hpp"

namespace quadtrack::target {
namespace {

constexpr double kMaxSamples = 100000.0;

// Steps of dt_s, the last one shortened to end on the horizon; a remainder below 1e-9 of a
// step is rounding of horizon/dt, not a step of its own.
int stepCount(const TargetPredictionOptions& options) {
  return static_cast<int>(std::ceil(options.horizon_s / options.dt_s - 1e-9));
}

void appendSample(double t_s, const CtrvState& x, const CtrvMatrix& P, TargetPrediction& prediction) {
  const double v = x[ctrv::kV];
  const double theta_rad = x[ctrv::kTheta];
  prediction.times_s.push_back(t_s);
  prediction.p_world_xy.emplace_back(x[ctrv::kPx], x[ctrv::kPy]);
  prediction.v_world_xy.emplace_back(v * std::cos(theta_rad), v * std::sin(theta_rad));
  prediction.position_covariance.push_back(P.topLeftCorner<2, 2>());
}

}  // namespace

bool TargetPredictionOptions::isValid(std::string* error) const {
  if (!std::isfinite(horizon_s) || horizon_s <= 0.0) {
    return common::reportInvalid(error, "horizon_s must be finite and > 0");
  }
  if (!std::isfinite(dt_s) || dt_s <= 0.0) return common::reportInvalid(error, "dt_s must be finite and > 0");
  if (dt_s > horizon_s) return common::reportInvalid(error, "dt_s must not exceed horizon_s");
  if (horizon_s / dt_s > kMaxSamples) {
    return common::reportInvalid(error, "horizon_s / dt_s must not exceed 100000 samples");
  }
  if (!(turn_rate_decay_s > 0.0)) return common::reportInvalid(error, "turn_rate_decay_s must be > 0");
  if (!(speed_decay_s > 0.0)) return common::reportInvalid(error, "speed_decay_s must be > 0");
  return true;
}

const char* toString(PredictionStatus status) {
  switch (status) {
    case PredictionStatus::kOk: return "ok";
    case PredictionStatus::kInvalidInput: return "invalid_input";
    case PredictionStatus::kNoTrack: return "no_track";
    case PredictionStatus::kNumericalError: return "numerical_error";
  }
  return "unknown";
}

double TargetPrediction::largestSigma(std::size_t k) const {
  // The larger eigenvalue of a symmetric 2 × 2 matrix: half the trace plus the root of the
  // squared half trace less the determinant (clamped against rounding).
  const Eigen::Matrix2d& P = position_covariance[k];
  const double half_trace = 0.5 * P.trace();
  const double spread = std::sqrt(std::max(0.0, half_trace * half_trace - P.determinant()));
  return std::sqrt(std::max(0.0, half_trace + spread));
}

TargetPrediction predictTarget(const TargetEkf& ekf, const TargetPredictionOptions& options) {
  TargetPrediction prediction;
  prediction.track_status = ekf.trackStatus();
  if (!options.isValid(&prediction.message)) return prediction;
  if (ekf.trackStatus() == TrackStatus::kUninitialised) {
    prediction.status = PredictionStatus::kNoTrack;
    prediction.message = "the filter has no estimate yet";
    return prediction;
  }
  CtrvState x = ekf.state();
  CtrvMatrix P = ekf.covariance();
  const double t0_s = static_cast<double>(ekf.stateTimeNs()) * 1e-9;
  const int steps = stepCount(options);
  appendSample(t0_s, x, P, prediction);
  double elapsed_s = 0.0;
  for (int k = 1; k <= steps; ++k) {
    const double next_s = k == steps ? options.horizon_s : k * options.dt_s;
    const double step_s = next_s - elapsed_s;
    // exp(−dt/∞) is exactly 1: without decay the prediction is the model's.
    x[ctrv::kThetaDot] *= std::exp(-step_s / options.turn_rate_decay_s);
    x[ctrv::kV] *= std::exp(-step_s / options.speed_decay_s);
    // x and P at the next sample: the model's mean, F P Fᵀ + Q for the covariance.
    propagateMeanAndCovariance(options.model, ekf.options().process_noise, step_s,
                               ekf.options().max_propagation_step_s, x, P);
    elapsed_s = next_s;
    appendSample(t0_s + elapsed_s, x, P, prediction);
  }
  if (!x.allFinite() || !P.allFinite()) {
    prediction = TargetPrediction{PredictionStatus::kNumericalError, "the propagation is not finite",
                                  ekf.trackStatus(), {}, {}, {}, {}};
    return prediction;
  }
  prediction.status = PredictionStatus::kOk;
  return prediction;
}

}  // namespace quadtrack::target
