#include "system/odometry.hpp"

#include <cmath>

#include "common/validation.hpp"

namespace quadtrack::system {
namespace {

control::VehicleState vehicleStateOf(const sim::QuadrotorState& state) {
  control::VehicleState vehicle;
  vehicle.p_world = state.p_world;
  vehicle.v_world = state.v_world;
  vehicle.q_world_body = state.q_world_body;
  vehicle.omega_body = state.omega_body;
  return vehicle;
}

}  // namespace

const char* toString(OdometryStatus status) {
  switch (status) {
    case OdometryStatus::kInitialising: return "initialising";
    case OdometryStatus::kTracking: return "tracking";
    case OdometryStatus::kLost: return "lost";
  }
  return "unknown";
}

void TruthOdometry::advance(std::int64_t, const sim::QuadrotorState& truth) { estimate_ = vehicleStateOf(truth); }

bool NoisyTruthOptions::isValid(std::string* error) const {
  const double sum = position_noise_m + velocity_noise_m_s + drift_m_per_sqrt_s;
  if (!(position_noise_m >= 0.0) || !(velocity_noise_m_s >= 0.0) || !(drift_m_per_sqrt_s >= 0.0) || !std::isfinite(sum)) {
    return common::reportInvalid(error, "odometry noise and drift must be finite and >= 0");
  }
  if (!(step_s > 0.0) || !std::isfinite(step_s)) return common::reportInvalid(error, "odometry step must be > 0");
  return true;
}

NoisyTruthOdometry::NoisyTruthOdometry(const NoisyTruthOptions& options, std::uint64_t seed)
    : options_(options), rng_(seed) {}

// The bias walks, then the white noise is drawn afresh; a noise of zero draws nothing, so
// that adding one kind of noise leaves the draws of the others as they were.
void NoisyTruthOdometry::advance(std::int64_t, const sim::QuadrotorState& truth) {
  truth_ = truth;
  std::normal_distribution<double> normal;
  auto draw = [&] { return Eigen::Vector3d(normal(rng_), normal(rng_), normal(rng_)); };
  if (options_.drift_m_per_sqrt_s > 0.0) bias_m_ += options_.drift_m_per_sqrt_s * std::sqrt(options_.step_s) * draw();
  white_p_m_ = options_.position_noise_m > 0.0 ? Eigen::Vector3d(options_.position_noise_m * draw()) : Eigen::Vector3d::Zero();
  white_v_m_s_ =
      options_.velocity_noise_m_s > 0.0 ? Eigen::Vector3d(options_.velocity_noise_m_s * draw()) : Eigen::Vector3d::Zero();
}

control::VehicleState NoisyTruthOdometry::estimate() const {
  control::VehicleState vehicle = vehicleStateOf(truth_);
  vehicle.p_world = truth_.p_world + bias_m_ + white_p_m_;
  vehicle.v_world = truth_.v_world + white_v_m_s_;
  return vehicle;
}

std::unique_ptr<Odometry> makeTruthOdometry(const NoisyTruthOptions& options, std::uint64_t seed) {
  if (options.exact()) return std::make_unique<TruthOdometry>();
  return std::make_unique<NoisyTruthOdometry>(options, seed);
}

}  // namespace quadtrack::system
