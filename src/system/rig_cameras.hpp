#pragma once
// The rig's cameras as sensors: a frame is rendered as the camera takes it, its global
// shutter open for the exposure while the body moves (motion blur), at a gain that changes
// from frame to frame, with each camera's own noise. The closed loop and `quadtrack render`
// take their images here, so a dataset and a flight see the same sensors.

#include <array>
#include <cstdint>

#include <Eigen/Geometry>

#include "common/gray_image.hpp"
#include "sim/render_world.hpp"
#include "sim/renderer.hpp"
#include "system/sim_setup.hpp"

namespace quadtrack::system {

/// The body's pose at an instant and its velocities there, from which the shutter's poses follow.
struct BodyMotion {
  Eigen::Isometry3d T_world_body = Eigen::Isometry3d::Identity();
  Eigen::Vector3d v_world = Eigen::Vector3d::Zero();     ///< m/s
  Eigen::Vector3d omega_body = Eigen::Vector3d::Zero();  ///< rad/s, body axes
};

/// The body's pose dt_s after the motion's instant at constant velocity and body rate.
Eigen::Isometry3d extrapolatePose(const BodyMotion& motion, double dt_s);

/// The gain factor of frame `frame`: exp(variation · ξ), ξ a standard normal drawn from
/// (seed, frame) alone, so that a frame's gain never depends on which frames came before.
double frameGainFactor(std::uint64_t seed, std::uint64_t frame, double variation);

/// One rig camera as a sensor: its renderer, its mounting and the exposure.
class CameraSensor {
 public:
  /// Throws std::invalid_argument as sim::Renderer does.
  CameraSensor(const sim::RenderWorld& world, const RigCamera& camera, const sim::RenderOptions& options,
               double exposure_s);

  /// The image exposed for exposure_s centred on the body's instant, at the renderer's gain
  /// × gain_factor; frame keys the noise.
  common::GrayImage take(const Eigen::Isometry3d& T_world_ugv, const BodyMotion& body, double gain_factor,
                         std::uint64_t frame) const;

 private:
  sim::Renderer renderer_;
  Eigen::Isometry3d T_body_cam_;
  double exposure_s_;
};

/// The infrared pair: one exposure for both (the D435i triggers them together, with one
/// gain), an independent noise stream per camera.
class StereoCameras {
 public:
  /// The rig's stereo pair in the scenario's world; throws common::InputError naming the
  /// `simulation.cameras` key that makes it invalid.
  StereoCameras(const scenario::Scenario& scenario, const SensorRig& rig, int render_threads);

  /// Left and right images of frame `frame` exposed around the body's instant.
  std::array<common::GrayImage, 2> take(const Eigen::Isometry3d& T_world_ugv, const BodyMotion& body,
                                        std::uint64_t frame) const;

 private:
  std::vector<CameraSensor> cameras_;
  std::uint64_t gain_seed_;
  double gain_variation_;
};

/// The tag camera as a sensor (its own noise and gain streams); throws common::InputError as
/// StereoCameras does.
class TagCamera {
 public:
  TagCamera(const scenario::Scenario& scenario, const SensorRig& rig, int render_threads);

  /// The image of frame `frame` exposed around the body's instant.
  common::GrayImage take(const Eigen::Isometry3d& T_world_ugv, const BodyMotion& body, std::uint64_t frame) const;

 private:
  CameraSensor camera_;
  std::uint64_t gain_seed_;
  double gain_variation_;
};

}  // namespace quadtrack::system
