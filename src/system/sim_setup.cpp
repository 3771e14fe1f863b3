#include "system/sim_setup.hpp"

#include <cmath>
#include <random>

#include <fmt/format.h>

#include "system/planning_map.hpp"
#include "common/input_error.hpp"
#include "common/random_draws.hpp"
#include "common/rotation.hpp"
#include "planning/corridor.hpp"

namespace quadtrack::system {
namespace {

// Optical axes (z forward, x right, y down) of a camera looking along body x (FLU body).
Eigen::Matrix3d forwardLooking() {
  Eigen::Matrix3d R_body_cam;
  R_body_cam.col(0) = -Eigen::Vector3d::UnitY();
  R_body_cam.col(1) = -Eigen::Vector3d::UnitZ();
  R_body_cam.col(2) = Eigen::Vector3d::UnitX();
  return R_body_cam;
}

// Optical axes of a camera looking down (−z), the image's x (its wide axis) along body x.
Eigen::Matrix3d downLooking() {
  Eigen::Matrix3d R_body_cam;
  R_body_cam.col(0) = Eigen::Vector3d::UnitX();
  R_body_cam.col(1) = -Eigen::Vector3d::UnitY();
  R_body_cam.col(2) = -Eigen::Vector3d::UnitZ();
  return R_body_cam;
}

// The D435i's infrared camera in one of its modes, undistorted (it rectifies on board):
// 640 × 480 at about 382 px focal length (80° × 64°), 848 × 480 at about 427 px (89° × 59°).
sim::CameraSpec infraredCamera(int width) {
  sim::CameraSpec spec;
  spec.width = width;
  spec.height = 480;
  spec.intrinsics.fx = spec.intrinsics.fy = width == 848 ? 427.0 : 382.0;
  spec.intrinsics.cx = 0.5 * (width - 1);
  spec.intrinsics.cy = 239.5;
  return spec;
}

// The infrared pair: 8 cm ahead of the IMU, the right camera `baseline_m` to the right of
// the left (−y in FLU), both centred on the body's x axis.
std::vector<RigCamera> infraredPair(int width, double baseline_m) {
  std::vector<RigCamera> pair;
  for (int k = 0; k < 2; ++k) {
    RigCamera camera;
    camera.name = fmt::format("cam{}", k);
    camera.spec = infraredCamera(width);
    camera.T_body_cam.linear() = forwardLooking();
    camera.T_body_cam.translation() = Eigen::Vector3d(0.08, baseline_m * (0.5 - k), 0.0);
    pair.push_back(camera);
  }
  return pair;
}

}  // namespace

SensorRig defaultSensorRig() {
  SensorRig rig;
  // 640 × 480 rather than 848 × 480: 25 % fewer pixels to render and track, the mode the
  // paper's VINS-Fusion configuration for the D435i uses.
  rig.stereo = infraredPair(640, 0.05);
  const sim::CameraSpec spec = infraredCamera(640);
  // The tag camera: 640 × 480 with a wide lens, 320 px focal length (90° × 74° field of
  // view), looking straight down with the image's wide axis along body x, which the yaw
  // control points at the target: the UAV lags or leads the target mostly along that axis.
  // With the tracking offset of 0.8 m straight above the tag it sees ±0.8 m along and
  // ±0.6 m across, and the 0.218 m tag still spans ~85 px. (A forward camera pitched 60°
  // down, the first choice, lost the tag whenever the UAV caught up with it; 75° lost it
  // whenever the UAV overtook it by a few centimetres.)
  rig.tag_camera.name = "tag_camera";
  rig.tag_camera.spec = spec;
  rig.tag_camera.spec.intrinsics.fx = rig.tag_camera.spec.intrinsics.fy = 320.0;
  rig.tag_camera.T_body_cam.linear() = downLooking();
  rig.tag_camera.T_body_cam.translation() = Eigen::Vector3d(0.1, 0.0, -0.03);
  rig.imu.T_body_imu = Eigen::Isometry3d::Identity();
  // What EuRoC V1_01's IMU shows with the rotors turning (its ADIS16448 on a hexacopter).
  rig.imu.vibration.acceleration_rms = 1.3;
  rig.imu.vibration.angular_rate_rms = 0.1;
  return rig;
}


vio::EurocCamera eurocCameraOf(const RigCamera& camera) {
  vio::EurocCamera e;
  e.name = camera.name;
  e.intrinsics = camera.spec.intrinsics;
  e.width = camera.spec.width;
  e.height = camera.spec.height;
  e.rate_hz = camera.rate_hz;
  e.T_body_cam = camera.T_body_cam;
  e.comment = "quadtrack simulated camera";
  return e;
}

std::vector<vio::EurocCamera> reportedStereoCameras(const SensorRig& rig, std::uint64_t seed) {
  std::vector<vio::EurocCamera> cameras;
  for (const RigCamera& camera : calibratedRig(rig, seed).stereo) {
    cameras.push_back(eurocCameraOf(camera));
    if (rig.exposure.time_offset_told) cameras.back().timeshift_cam_imu_s = -rig.exposure.time_offset_s;
  }
  return cameras;
}

vio::EurocImu eurocImuOf(const sim::ImuParameters& imu) {
  vio::EurocImu e;
  e.gyroscope_noise_density = imu.gyroscope_noise_density;
  e.gyroscope_random_walk = imu.gyroscope_random_walk;
  e.accelerometer_noise_density = imu.accelerometer_noise_density;
  e.accelerometer_random_walk = imu.accelerometer_random_walk;
  e.rate_hz = imu.rate_hz;
  e.T_body_imu = imu.T_body_imu;
  e.comment = "quadtrack simulated IMU (BMI055-class densities)";
  return e;
}

namespace {

// I + scale errors on the diagonal + couplings off it.
Eigen::Matrix3d sensitivityDraw(double scale, double coupling, std::mt19937_64* rng) {
  Eigen::Matrix3d M = Eigen::Matrix3d::Identity();
  M.diagonal() += scale * common::standardNormal3(*rng);
  const Eigen::Vector3d upper = common::standardNormal3(*rng);
  const Eigen::Vector3d lower = common::standardNormal3(*rng);
  M(0, 1) = coupling * upper[0], M(0, 2) = coupling * upper[1], M(1, 2) = coupling * upper[2];
  M(1, 0) = coupling * lower[0], M(2, 0) = coupling * lower[1], M(2, 1) = coupling * lower[2];
  return M;
}

// Streams of their own for the calibration's draws.
constexpr std::uint64_t kImuAxesStream = 0x1d8e4e27c47d124fULL;
constexpr std::uint64_t kCameraCalibrationStream = 0x2545f4914f6cdd1dULL;

}  // namespace

SensorRig calibratedRig(const SensorRig& rig, std::uint64_t seed) {
  SensorRig reported = rig;
  reported.imu.gyroscope_sensitivity.setIdentity();
  reported.imu.accelerometer_sensitivity.setIdentity();
  const CalibrationError& e = rig.calibration;
  std::mt19937_64 rng(seed ^ kCameraCalibrationStream);
  // The D435i rectifies its pair on board: one set of intrinsics for both and an exact
  // left-right transform, so the errors are the pair's: its intrinsics, and its mounting
  // against the IMU (one body-frame error E for both: T_body_cam' = E T_body_cam).
  const Eigen::Vector3d focal = e.intrinsics_px * common::standardNormal3(rng);
  const Eigen::Vector3d centre = e.intrinsics_px * common::standardNormal3(rng);
  Eigen::Isometry3d E = Eigen::Isometry3d::Identity();
  E.linear() = common::expSO3(e.extrinsic_rotation_rad * common::standardNormal3(rng));
  E.translation() = e.extrinsic_translation_m * common::standardNormal3(rng);
  for (RigCamera& camera : reported.stereo) {
    common::PinholeCamera& K = camera.spec.intrinsics;
    K.fx += focal[0], K.fy += focal[1], K.cx += centre[0], K.cy += centre[1];
    camera.T_body_cam = E * camera.T_body_cam;
  }
  return reported;
}

SensorRig sensorRigFor(const scenario::Scenario& scenario) {
  SensorRig rig = defaultSensorRig();
  const scenario::SimulationSpec& sim_spec = scenario.simulation;
  sim::ImuParameters& imu = rig.imu;
  imu.gyroscope_noise_density = sim_spec.imu.gyroscope_noise_density.value_or(imu.gyroscope_noise_density);
  imu.gyroscope_random_walk = sim_spec.imu.gyroscope_random_walk.value_or(imu.gyroscope_random_walk);
  imu.accelerometer_noise_density = sim_spec.imu.accelerometer_noise_density.value_or(imu.accelerometer_noise_density);
  imu.accelerometer_random_walk = sim_spec.imu.accelerometer_random_walk.value_or(imu.accelerometer_random_walk);
  imu.rate_hz = sim_spec.imu.rate.value_or(imu.rate_hz);
  imu.vibration.acceleration_rms = sim_spec.imu.vibration_acceleration.value_or(imu.vibration.acceleration_rms);
  imu.vibration.angular_rate_rms = sim_spec.imu.vibration_angular_rate.value_or(imu.vibration.angular_rate_rms);
  imu.vibration.hover_rotor_speed = sim::hoverRotorSpeed(quadrotorFor(scenario));
  const scenario::SimulationSpec::Calibration& c = sim_spec.calibration;
  CalibrationError& calibration = rig.calibration;
  calibration.imu_scale = c.imu_scale.value_or(calibration.imu_scale);
  calibration.imu_misalignment_rad = c.imu_misalignment.value_or(calibration.imu_misalignment_rad);
  calibration.intrinsics_px = c.intrinsics.value_or(calibration.intrinsics_px);
  calibration.extrinsic_rotation_rad = c.extrinsic_rotation.value_or(calibration.extrinsic_rotation_rad);
  calibration.extrinsic_translation_m = c.extrinsic_translation.value_or(calibration.extrinsic_translation_m);
  std::mt19937_64 axes(scenario.seed ^ kImuAxesStream);
  imu.gyroscope_sensitivity = sensitivityDraw(calibration.imu_scale, calibration.imu_misalignment_rad, &axes);
  imu.accelerometer_sensitivity = sensitivityDraw(calibration.imu_scale, calibration.imu_misalignment_rad, &axes);
  std::string error;
  if (!imu.isValid(&error)) throw common::InputError(fmt::format("{}: simulation.imu: {}", scenario.source, error));
  const scenario::SimulationSpec::Cameras& cameras = sim_spec.cameras;
  if (cameras.stereo_resolution || cameras.stereo_baseline) {
    const int width = cameras.stereo_resolution ? static_cast<int>(cameras.stereo_resolution->x()) : rig.stereo[0].spec.width;
    const double baseline = cameras.stereo_baseline.value_or(
        (rig.stereo[0].T_body_cam.translation() - rig.stereo[1].T_body_cam.translation()).norm());
    rig.stereo = infraredPair(width, baseline);
  }
  if (cameras.rate) {
    for (RigCamera& camera : rig.stereo) camera.rate_hz = *cameras.rate;
    rig.tag_camera.rate_hz = *cameras.rate;
  }
  CameraExposure& exposure = rig.exposure;
  exposure.exposure_s = cameras.exposure.value_or(exposure.exposure_s);
  exposure.gain_variation = cameras.gain_variation.value_or(exposure.gain_variation);
  exposure.time_offset_s = cameras.time_offset.value_or(exposure.time_offset_s);
  exposure.time_offset_told = cameras.time_offset_told.value_or(exposure.time_offset_told);
  exposure.time_offset_estimated = cameras.time_offset_estimated.value_or(exposure.time_offset_estimated);
  // An exposure no longer than a frame period: the next frame's shutter cannot open before this one closes.
  if (exposure.exposure_s * rig.stereo[0].rate_hz > 1.0) {
    throw common::InputError(fmt::format("{}: simulation.cameras.exposure: {} s is longer than a frame at {} Hz",
                                         scenario.source, exposure.exposure_s, rig.stereo[0].rate_hz));
  }
  return rig;
}

sim::QuadrotorParameters quadrotorFor(const scenario::Scenario& scenario) {
  const scenario::SimulationSpec::Quadrotor& q = scenario.simulation.quadrotor;
  sim::QuadrotorParameters p;
  p.mass_kg = q.mass.value_or(p.mass_kg);
  p.inertia_diag_kg_m2 = q.inertia.value_or(p.inertia_diag_kg_m2);
  p.arm_length_m = q.arm_length.value_or(p.arm_length_m);
  p.thrust_coefficient = q.thrust_coefficient.value_or(p.thrust_coefficient);
  p.drag_torque_coefficient = q.drag_torque_coefficient.value_or(p.drag_torque_coefficient);
  p.motor_time_constant_s = q.motor_time_constant.value_or(p.motor_time_constant_s);
  if (q.rotor_speed) p.min_rotor_speed_rad_s = q.rotor_speed->x(), p.max_rotor_speed_rad_s = q.rotor_speed->y();
  p.linear_drag_n_s_m = q.linear_drag.value_or(p.linear_drag_n_s_m);
  std::string error;
  if (!p.isValid(&error)) throw common::InputError(fmt::format("{}: simulation.quadrotor: {}", scenario.source, error));
  return p;
}

sim::RenderOptions renderOptionsFor(const scenario::Scenario& scenario, int threads) {
  sim::RenderOptions options;
  options.threads = threads;
  options.noise_seed = scenario.seed;
  options.noise_sigma = scenario.simulation.cameras.noise.value_or(options.noise_sigma);
  // Image-space blur: the exposure's blur for the cost of about one sharp frame (the
  // sub-frame reference would cost one frame per sample).
  options.motion_blur_model = sim::MotionBlurModel::kImageSpace;
  options.motion_blur_samples = 16;
  std::string error;
  if (!options.isValid(&error)) throw common::InputError(fmt::format("{}: simulation.cameras: {}", scenario.source, error));
  return options;
}

sim::RenderWorld renderWorldFor(const scenario::Scenario& scenario) {
  sim::RenderWorld world;
  world.bounds = scenario.world.bounds;
  world.obstacles = scenario.world.obstacles;
  world.texture_seed = scenario.seed;
  world.tag.family = scenario.target.tag.family;
  world.tag.id = scenario.target.tag.id;
  world.tag.size_m = scenario.target.tag.size;
  // The tag lies on the body's top, whose height is the scenario's tag height.
  world.ugv.body_size_m.z() = scenario.target.height;
  world.tag.T_ugv_tag = sim::flatTagOnUgv(scenario.target.height);
  world.ugv_present = !scenario.target.waypoints.empty();
  const scenario::SimulationSpec::Scene& scene = scenario.simulation.scene;
  world.plain_albedo = scene.plain_albedo.value_or(world.plain_albedo);
  const auto plainRoomFace = [&](int axis, bool max_side) { world.plain_surfaces.push_back(sim::roomSurfaceId(axis, max_side)); };
  for (const std::string& name : scene.plain) {
    if (name == "floor") plainRoomFace(2, false);
    if (name == "ceiling") plainRoomFace(2, true);
    if (name == "walls" || name == "wall_x_min") plainRoomFace(0, false);
    if (name == "walls" || name == "wall_x_max") plainRoomFace(0, true);
    if (name == "walls" || name == "wall_y_min") plainRoomFace(1, false);
    if (name == "walls" || name == "wall_y_max") plainRoomFace(1, true);
    if (name != "obstacles") continue;
    for (std::size_t i = 0; i < world.obstacles.size(); ++i) {
      for (int face = 0; face < 6; ++face) world.plain_surfaces.push_back(sim::obstacleSurfaceId(i, face / 2, face % 2 == 1));
    }
  }
  return world;
}

sim::UgvPath ugvPathFor(const scenario::Scenario& scenario) {
  sim::UgvOptions options;
  options.speed_m_s = scenario.target.speed;
  if (scenario.target.max_turn_rate) options.max_turn_rate_rad_s = *scenario.target.max_turn_rate;
  if (scenario.target.max_acceleration) options.max_acceleration_m_s2 = *scenario.target.max_acceleration;
  std::string error;
  std::optional<sim::UgvPath> path = sim::UgvPath::create(scenario.target.waypoints, options, &error);
  if (!path) throw common::InputError(fmt::format("{}: target.path: {}", scenario.source, error));
  return *path;
}

common::AxisBox freeBoxAroundStart(const scenario::Scenario& scenario, double max_edge_m) {
  const map::VoxelGrid grid = buildPlanningMap(scenario);
  const std::optional<map::VoxelIndex> start = grid.indexOf(scenario.uav.start_position);
  planning::CorridorOptions options;
  options.max_box_size = max_edge_m;
  const planning::CorridorResult cube = start ? planning::buildCorridor(grid, {*start}, options) : planning::CorridorResult{};
  if (!cube.ok()) throw common::InputError(fmt::format("{}: no free space around the UAV start", scenario.source));
  return cube.corridor.boxes.front().box;
}

control::GeometricControllerOptions geometricControllerOptionsFor(const sim::QuadrotorParameters& quadrotor,
                                                                  double min_thrust_fraction, double max_thrust_fraction) {
  control::GeometricControllerOptions geometric;
  geometric.mass_kg = quadrotor.mass_kg;
  geometric.gravity_m_s2 = quadrotor.gravity_m_s2;
  geometric.rotor_drag_n_s_m = quadrotor.linear_drag_n_s_m;
  const double full_thrust_n = 4.0 * quadrotor.thrust_coefficient * quadrotor.max_rotor_speed_rad_s * quadrotor.max_rotor_speed_rad_s;
  geometric.min_thrust_n = min_thrust_fraction * full_thrust_n;
  geometric.max_thrust_n = max_thrust_fraction * full_thrust_n;
  return geometric;
}

}  // namespace quadtrack::system
