#include "system/rig_cameras.hpp"

#include <cmath>
#include <random>
#include <stdexcept>

#include <fmt/format.h>

#include "common/input_error.hpp"
#include "common/random_draws.hpp"
#include "common/rotation.hpp"

namespace quadtrack::system {
namespace {

// Seeds of the cameras' noise and gain streams, apart from each other and from the
// scenario's other streams (splitmix64's finaliser of the scenario seed and a stream id).
std::uint64_t streamSeed(std::uint64_t scenario_seed, std::uint64_t stream) {
  return common::mixBits(scenario_seed + 0x9e3779b97f4a7c15ULL * (stream + 1));
}

constexpr std::uint64_t kLeftNoise = 1;
constexpr std::uint64_t kRightNoise = 2;
constexpr std::uint64_t kStereoGain = 3;
constexpr std::uint64_t kTagGain = 4;

}  // namespace

Eigen::Isometry3d extrapolatePose(const BodyMotion& motion, double dt_s) {
  Eigen::Isometry3d T = motion.T_world_body;
  T.translation() += dt_s * motion.v_world;
  T.linear() = motion.T_world_body.linear() * common::expSO3(dt_s * motion.omega_body);
  return T;
}

double frameGainFactor(std::uint64_t seed, std::uint64_t frame, double variation) {
  if (variation == 0.0) return 1.0;
  std::mt19937_64 rng(streamSeed(seed, frame));
  std::normal_distribution<double> normal(0.0, 1.0);
  return std::exp(variation * normal(rng));
}

CameraSensor::CameraSensor(const sim::RenderWorld& world, const RigCamera& camera, const sim::RenderOptions& options,
                           double exposure_s)
    : renderer_(world, camera.spec, options), T_body_cam_(camera.T_body_cam), exposure_s_(exposure_s) {}

common::GrayImage CameraSensor::take(const Eigen::Isometry3d& T_world_ugv, const BodyMotion& body, double gain_factor,
                                     std::uint64_t frame) const {
  const double half = 0.5 * exposure_s_;
  const Eigen::Isometry3d T_world_cam_open = extrapolatePose(body, -half) * T_body_cam_;
  const Eigen::Isometry3d T_world_cam_close = extrapolatePose(body, half) * T_body_cam_;
  return renderer_.renderExposure(T_world_ugv, T_world_cam_open, T_world_cam_close, gain_factor, frame);
}

StereoCameras::StereoCameras(const scenario::Scenario& scenario, const SensorRig& rig, int render_threads)
    : gain_seed_(streamSeed(scenario.seed, kStereoGain)), gain_variation_(rig.exposure.gain_variation) {
  if (rig.stereo.size() != 2) throw common::InputError(scenario.source + ": the rig needs a stereo pair");
  const sim::RenderWorld world = renderWorldFor(scenario);
  for (std::size_t k = 0; k < 2; ++k) {
    sim::RenderOptions options = renderOptionsFor(scenario, render_threads);
    options.noise_seed = streamSeed(scenario.seed, k == 0 ? kLeftNoise : kRightNoise);
    cameras_.emplace_back(world, rig.stereo[k], options, rig.exposure.exposure_s);
  }
}

std::array<common::GrayImage, 2> StereoCameras::take(const Eigen::Isometry3d& T_world_ugv, const BodyMotion& body,
                                                     std::uint64_t frame) const {
  const double gain = frameGainFactor(gain_seed_, frame, gain_variation_);
  return {cameras_[0].take(T_world_ugv, body, gain, frame), cameras_[1].take(T_world_ugv, body, gain, frame)};
}

TagCamera::TagCamera(const scenario::Scenario& scenario, const SensorRig& rig, int render_threads)
    : camera_(renderWorldFor(scenario), rig.tag_camera, renderOptionsFor(scenario, render_threads),
              rig.exposure.exposure_s),
      gain_seed_(streamSeed(scenario.seed, kTagGain)),
      gain_variation_(rig.exposure.gain_variation) {}

common::GrayImage TagCamera::take(const Eigen::Isometry3d& T_world_ugv, const BodyMotion& body,
                                  std::uint64_t frame) const {
  return camera_.take(T_world_ugv, body, frameGainFactor(gain_seed_, frame, gain_variation_), frame);
}

}  // namespace quadtrack::system
