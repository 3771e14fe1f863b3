#pragma once
// What the simulator needs from a scenario: the rendered world (room, boxes, UGV and its
// tag), the UGV's path, the sensor rig of paper section V-A, and a free box to fly in.

#include <string>
#include <vector>

#include "common/axis_box.hpp"
#include "control/geometric_controller.hpp"
#include "sim/imu_model.hpp"
#include "sim/quadrotor.hpp"
#include "sim/render_world.hpp"
#include "sim/renderer.hpp"
#include "sim/ugv.hpp"
#include "scenario/scenario.hpp"
#include "vio/euroc_dataset.hpp"

namespace quadtrack::system {

/// One camera of the rig: name (EuRoC folder), spec, mounting and frame rate.
struct RigCamera {
  std::string name;
  sim::CameraSpec spec;
  Eigen::Isometry3d T_body_cam = Eigen::Isometry3d::Identity();
  double rate_hz = 30.0;
};

/// How the rig's cameras expose a frame (`simulation.cameras`), beyond the renderer's noise.
struct CameraExposure {
  /// s the global shutter is open, the image integrated while the camera moves; the D435i's
  /// infrared auto-exposure settles at a few ms in a lit room.
  double exposure_s = 0.004;
  /// Std. dev. of the log of each frame's gain: the auto-exposure's changes between frames.
  double gain_variation = 0.02;
  /// s, image stamps minus the exposure's middle on the IMU's clock: a D435i's camera and
  /// IMU stamps differ by a few ms (Kalibr's timeshift_cam_imu).
  double time_offset_s = 0.003;
  /// Whether the VIO is told time_offset_s (a calibrated rig) or ignores it.
  bool time_offset_told = true;
  /// Whether the VIO estimates online what is left of the offset after what it was told
  /// (all of it when not told).
  bool time_offset_estimated = false;
};

/// What is left after calibrating the rig (`simulation.calibration`): the IMU's axes differ
/// from the ideal the VIO assumes, and the cameras' intrinsics and mounting as a calibration
/// reports them differ from the truth the renderer draws with. Standard deviations.
struct CalibrationError {
  /// Scale-factor error of each IMU axis: the BMI055's ±1-2 % sensitivity tolerance after a
  /// factory calibration of the D435i's IMU.
  double imu_scale = 0.002;
  double imu_misalignment_rad = 0.002;          ///< each cross-axis coupling of the IMU
  double intrinsics_px = 0.5;                   ///< fx, fy, cx, cy: a Kalibr residual on a D435i
  double extrinsic_rotation_rad = 0.002;        ///< per axis of the stereo pair's mounting on the body
  double extrinsic_translation_m = 0.001;       ///< per axis of the stereo pair's mounting on the body
};

/// The sensors of paper section V-A: a D435i-like forward stereo pair (640 × 480 grey,
/// 50 mm baseline, 30 Hz) and its 200 Hz IMU at the body origin (body frame = IMU frame,
/// EuRoC's convention, so that ground truth is the IMU's pose) shaken by the rotors, and
/// the colour camera for the tag, looking down. The renderer draws luminance only: the
/// detector works on grey.
struct SensorRig {
  std::vector<RigCamera> stereo;  ///< cam0 (left), cam1 (right)
  RigCamera tag_camera;           ///< 640 × 480, 90° × 74° field of view, 30 Hz, looking down
  /// With the rotor vibration of a quadrotor (hover speed set by sensorRigFor) and, from
  /// sensorRigFor, the axes' sensitivities the calibration error draws.
  sim::ImuParameters imu;
  CameraExposure exposure;        ///< every camera's
  CalibrationError calibration;   ///< what calibratedRig reports differently
};

/// The default rig.
SensorRig defaultSensorRig();

/// The rig as its calibration reports it to the VIO and in datasets: the stereo pair's
/// intrinsics and its mounting on the body off by draws of rig.calibration from the seed
/// (one error for the pair, rectified as the D435i's: their relative pose stays exact), the
/// IMU's axes ideal (the calibration models no sensitivities). The tag camera is as it is.
SensorRig calibratedRig(const SensorRig& rig, std::uint64_t seed);

/// A rig camera as a dataset (and the VIO) describes it: intrinsics, size, rate, T_body_cam.
vio::EurocCamera eurocCameraOf(const RigCamera& camera);

/// The stereo pair as the rig's calibration files report it (a dataset's, a bag's Kalibr
/// files): calibratedRig's cameras of `rig`, with the cameras' time shift when the rig tells
/// it (Kalibr's timeshift_cam_imu: t_imu = t_cam + shift, the stamps being time_offset late).
std::vector<vio::EurocCamera> reportedStereoCameras(const SensorRig& rig, std::uint64_t seed);

/// The rig's IMU as imu0/sensor.yaml describes it: densities, rate, T_body_imu.
vio::EurocImu eurocImuOf(const sim::ImuParameters& imu);

/// The default rig with the scenario's `simulation.imu` and `simulation.cameras` overrides,
/// the IMU's vibration referred to the scenario's quadrotor's hover speed. Throws
/// common::InputError naming the key when the result is invalid.
SensorRig sensorRigFor(const scenario::Scenario& scenario);

/// The simulator's quadrotor with the scenario's `simulation.quadrotor` overrides. Throws
/// common::InputError naming the key when the result is invalid.
sim::QuadrotorParameters quadrotorFor(const scenario::Scenario& scenario);

/// The position controller for that quadrotor: its mass and gravity, its rotor drag
/// compensated, the thrust between these fractions of its full thrust (the loop's
/// min_thrust_fraction and max_thrust_fraction).
control::GeometricControllerOptions geometricControllerOptionsFor(const sim::QuadrotorParameters& quadrotor,
                                                                  double min_thrust_fraction, double max_thrust_fraction);

/// Rendering options for the scenario: its seed for the noise, `simulation.cameras.noise`,
/// and the image-space motion blur (at most 16 lookups a pixel).
sim::RenderOptions renderOptionsFor(const scenario::Scenario& scenario, int threads);

/// The scenario as the renderer sees it: bounds, boxes, texture seed, UGV and tag, and the
/// plain surfaces of `simulation.scene`.
sim::RenderWorld renderWorldFor(const scenario::Scenario& scenario);

/// The UGV's path through the scenario's waypoints at target.path.speed. Throws
/// common::InputError when the waypoints do not make a path.
sim::UgvPath ugvPathFor(const scenario::Scenario& scenario);

/// The largest free cube (of the map inflated by the UAV radius) grown around the UAV's
/// start: where an excitation flight stays clear of every obstacle.
common::AxisBox freeBoxAroundStart(const scenario::Scenario& scenario, double max_edge_m);

}  // namespace quadtrack::system
