#include "scenario/scenario.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <limits>

#include <fmt/format.h>

#include "common/file_io.hpp"
#include "common/yaml_reader.hpp"
#include "scenario/builtin_scenarios.hpp"

namespace quadtrack::scenario {
namespace {

using common::AxisBox;
using common::InputError;
using common::YamlMap;
using common::YamlValue;

// The planning map holds a byte per voxel and A* 16 bytes of search state: 1e8 voxels is
// 1.7 GB. Beyond that the resolution is surely a typo.
constexpr double kMaxVoxels = 1.0e8;

double positive(const YamlValue& value) {
  const double x = value.asDouble();
  if (x <= 0.0) value.fail(fmt::format("must be greater than 0, got {}", x));
  return x;
}

double nonNegative(const YamlValue& value) {
  const double x = value.asDouble();
  if (x < 0.0) value.fail(fmt::format("must be 0 or more, got {}", x));
  return x;
}

AxisBox readBox(const YamlValue& value) {
  YamlMap map = value.asMap();
  const YamlValue min_value = map.required("min");
  AxisBox box{min_value.asVector3(), map.required("max").asVector3()};
  map.finish();
  for (int axis = 0; axis < 3; ++axis) {
    if (!(box.min[axis] < box.max[axis])) {
      min_value.fail(fmt::format("min must be less than max on every axis, but on axis {} min = {} and max = {}",
                                 "xyz"[axis], box.min[axis], box.max[axis]));
    }
  }
  return box;
}

WorldSpec readWorld(const YamlValue& value, const std::string& scenario_folder) {
  YamlMap map = value.asMap();
  WorldSpec world;
  world.bounds = readBox(map.required("bounds"));
  const YamlValue resolution = map.required("resolution");
  world.resolution = positive(resolution);
  // Counted as map::VoxelGrid counts: whole voxels per axis, the last one possibly partial.
  const Eigen::Array3d cells = (world.bounds.size() / world.resolution).array().ceil().max(1.0);
  if (cells.prod() > kMaxVoxels) {
    resolution.fail(fmt::format("{} m over these bounds gives {:.3g} voxels, more than {:.3g}", world.resolution,
                                cells.prod(), kMaxVoxels));
  }
  for (const YamlValue& obstacle : map.required("obstacles").asSequence()) world.obstacles.push_back(readBox(obstacle));
  if (auto pointcloud = map.optional("pointcloud")) {
    std::filesystem::path path = pointcloud->asString();
    if (path.empty()) pointcloud->fail("expected the path of a PCD file");
    if (path.is_relative() && !scenario_folder.empty()) path = std::filesystem::path(scenario_folder) / path;
    world.pointcloud_path = path.string();
  }
  map.finish();
  return world;
}

UavSpec readUav(const YamlValue& value, const WorldSpec& world) {
  YamlMap map = value.asMap();
  UavSpec uav;
  YamlMap start = map.required("start").asMap();
  const YamlValue position = start.required("position");
  uav.start_position = position.asVector3();
  uav.start_yaw = start.required("yaw").asDouble();
  start.finish();
  const YamlValue radius = map.required("radius");
  uav.radius = positive(radius);
  if (2.0 * uav.radius >= world.bounds.size().minCoeff()) radius.fail("the UAV does not fit inside world.bounds");
  const bool sphere_inside = (uav.start_position.array() - uav.radius >= world.bounds.min.array()).all() &&
                             (uav.start_position.array() + uav.radius <= world.bounds.max.array()).all();
  if (!sphere_inside) position.fail(fmt::format("the UAV sphere (radius {} m) must start inside world.bounds", uav.radius));
  for (std::size_t i = 0; i < world.obstacles.size(); ++i) {
    const AxisBox& box = world.obstacles[i];
    const bool strictly_inside = (uav.start_position.array() > box.min.array()).all() &&
                                 (uav.start_position.array() < box.max.array()).all();
    if (strictly_inside) {
      position.fail(fmt::format("the start lies inside world.obstacles[{}]", i));
    }
  }
  YamlMap limits = map.required("limits").asMap();
  uav.max_velocity = positive(limits.required("velocity"));
  uav.max_acceleration = positive(limits.required("acceleration"));
  limits.finish();
  map.finish();
  return uav;
}

TagSpec readTag(const YamlValue& value) {
  YamlMap map = value.asMap();
  TagSpec tag;
  const YamlValue family = map.required("family");
  tag.family = family.asString();
  const std::optional<int> family_size = tagFamilySize(tag.family);
  if (!family_size) {
    family.fail(fmt::format("unknown AprilTag family '{}' (known: tag36h11, tag36h10, tag25h9, tag16h5, tagCircle21h7, "
                            "tagCircle49h12, tagStandard41h12, tagStandard52h13, tagCustom48h12)",
                            tag.family));
  }
  const YamlValue id = map.required("id");
  const std::int64_t id_value = id.asInt64();
  if (id_value < 0 || id_value >= *family_size) {
    id.fail(fmt::format("{} has ids 0 to {}, got {}", tag.family, *family_size - 1, id_value));
  }
  tag.id = static_cast<int>(id_value);
  tag.size = positive(map.required("size"));
  map.finish();
  return tag;
}

std::optional<double> optionalPositive(YamlMap& map, const std::string& key) {
  const std::optional<YamlValue> value = map.optional(key);
  return value ? std::optional<double>(positive(*value)) : std::nullopt;
}

TargetSpec readTarget(const YamlValue& value, const WorldSpec& world) {
  YamlMap map = value.asMap();
  TargetSpec target;
  target.tag = readTag(map.required("tag"));
  const YamlValue height = map.required("height");
  target.height = nonNegative(height);
  if (target.height >= world.bounds.size().z()) height.fail("the tag would be above world.bounds");
  YamlMap path = map.required("path").asMap();
  target.speed = nonNegative(path.required("speed"));
  const YamlValue waypoints = path.required("waypoints");
  for (const YamlValue& waypoint : waypoints.asSequence()) {
    const Eigen::Vector2d p = waypoint.asVector2();
    if ((p.array() < world.bounds.min.head<2>().array()).any() || (p.array() > world.bounds.max.head<2>().array()).any()) {
      waypoint.fail("the waypoint lies outside world.bounds");
    }
    target.waypoints.push_back(p);
  }
  if (target.waypoints.empty()) waypoints.fail("expected at least one waypoint");
  // `laps`: the route driven this many times, from its last waypoint back to its first
  // between laps (a long looping route, as a soak test flies), unrolled here.
  if (const std::optional<YamlValue> laps = path.optional("laps")) {
    const std::int64_t n = laps->asInt64();
    constexpr std::int64_t kMaxWaypoints = 1'000'000;
    if (n < 1 || n > kMaxWaypoints / static_cast<std::int64_t>(target.waypoints.size())) {  // n * size overflowed
      laps->fail(fmt::format("expected 1 or more laps, at most {} waypoints in all", kMaxWaypoints));
    }
    if (n > 1 && target.waypoints.size() < 2) laps->fail("a route of one waypoint has no lap to repeat");
    const std::vector<Eigen::Vector2d> lap = target.waypoints;
    for (std::int64_t k = 1; k < n; ++k) target.waypoints.insert(target.waypoints.end(), lap.begin(), lap.end());
  }
  target.max_turn_rate = optionalPositive(path, "max_turn_rate");
  target.max_acceleration = optionalPositive(path, "max_acceleration");
  path.finish();
  map.finish();
  return target;
}

TrackingSpec readTracking(const YamlValue& value) {
  YamlMap map = value.asMap();
  TrackingSpec tracking;
  tracking.offset = map.required("offset").asVector3();
  YamlMap weights = map.required("weights").asMap();
  tracking.weight_tracking = nonNegative(weights.required("tracking"));
  tracking.weight_length = nonNegative(weights.required("length"));
  weights.finish();
  map.finish();
  return tracking;
}

std::string readName(const YamlValue& value) {
  const std::string name = value.asString();
  const bool valid = !name.empty() && name.size() <= 128 && name.find_first_not_of(
      "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-.") == std::string::npos;
  if (!valid) value.fail("expected a name of letters, digits, '_', '-' or '.' (it names the run folder)");
  return name;
}

std::optional<double> optionalNonNegative(YamlMap& map, const std::string& key) {
  const std::optional<YamlValue> value = map.optional(key);
  return value ? std::optional<double>(nonNegative(*value)) : std::nullopt;
}

std::optional<Eigen::Vector3d> optionalPositiveVector3(YamlMap& map, const std::string& key) {
  const std::optional<YamlValue> value = map.optional(key);
  if (!value) return std::nullopt;
  const Eigen::Vector3d v = value->asVector3();
  if ((v.array() <= 0.0).any()) value->fail("every component must be greater than 0");
  return v;
}

SimulationSpec::Quadrotor readQuadrotor(const YamlValue& value) {
  YamlMap map = value.asMap();
  SimulationSpec::Quadrotor q;
  q.mass = optionalPositive(map, "mass");
  q.inertia = optionalPositiveVector3(map, "inertia");
  q.arm_length = optionalPositive(map, "arm_length");
  q.thrust_coefficient = optionalPositive(map, "thrust_coefficient");
  q.drag_torque_coefficient = optionalPositive(map, "drag_torque_coefficient");
  q.motor_time_constant = optionalPositive(map, "motor_time_constant");
  if (const std::optional<YamlValue> speed = map.optional("rotor_speed")) {
    const Eigen::Vector2d range = speed->asVector2();
    if (!(range.x() >= 0.0 && range.y() > range.x())) speed->fail("expected [min, max] with 0 <= min < max, rad/s");
    q.rotor_speed = range;
  }
  if (const std::optional<YamlValue> drag = map.optional("linear_drag")) {
    const Eigen::Vector3d d = drag->asVector3();
    if ((d.array() < 0.0).any()) drag->fail("every component must be 0 or more");
    q.linear_drag = d;
  }
  map.finish();
  return q;
}

SimulationSpec::Imu readImu(const YamlValue& value) {
  YamlMap map = value.asMap();
  SimulationSpec::Imu imu;
  imu.gyroscope_noise_density = optionalNonNegative(map, "gyroscope_noise_density");
  imu.gyroscope_random_walk = optionalNonNegative(map, "gyroscope_random_walk");
  imu.accelerometer_noise_density = optionalNonNegative(map, "accelerometer_noise_density");
  imu.accelerometer_random_walk = optionalNonNegative(map, "accelerometer_random_walk");
  imu.rate = optionalPositive(map, "rate");
  imu.vibration_acceleration = optionalNonNegative(map, "vibration_acceleration");
  imu.vibration_angular_rate = optionalNonNegative(map, "vibration_angular_rate");
  map.finish();
  return imu;
}

SimulationSpec::Cameras readCameras(const YamlValue& value) {
  YamlMap map = value.asMap();
  SimulationSpec::Cameras cameras;
  cameras.rate = optionalPositive(map, "rate");
  cameras.noise = optionalNonNegative(map, "noise");
  if (const std::optional<YamlValue> exposure = map.optional("exposure")) {
    cameras.exposure = exposure->asDouble();
    if (!(*cameras.exposure >= 0.0 && *cameras.exposure <= 0.03)) exposure->fail("expected an exposure in [0, 0.03] s");
  }
  cameras.gain_variation = optionalNonNegative(map, "gain_variation");
  if (const std::optional<YamlValue> offset = map.optional("time_offset")) {
    cameras.time_offset = offset->asDouble();
    if (!(std::abs(*cameras.time_offset) <= 0.1)) offset->fail("expected a time offset in [-0.1, 0.1] s");
  }
  if (const std::optional<YamlValue> told = map.optional("time_offset_told")) cameras.time_offset_told = told->asBool();
  if (const std::optional<YamlValue> estimated = map.optional("time_offset_estimated")) {
    cameras.time_offset_estimated = estimated->asBool();
  }
  if (const std::optional<YamlValue> baseline = map.optional("stereo_baseline")) {
    cameras.stereo_baseline = baseline->asDouble();
    if (!(*cameras.stereo_baseline > 0.0 && *cameras.stereo_baseline <= 1.0)) {
      baseline->fail("expected a baseline in (0, 1] m");
    }
  }
  if (const std::optional<YamlValue> resolution = map.optional("stereo_resolution")) {
    const Eigen::Vector2d size = resolution->asVector2();
    if (size != Eigen::Vector2d(848, 480) && size != Eigen::Vector2d(640, 480)) {
      resolution->fail("expected [848, 480] or [640, 480], the D435i's infrared modes");
    }
    cameras.stereo_resolution = size;
  }
  map.finish();
  return cameras;
}

SimulationSpec::Scene readScene(const YamlValue& value) {
  YamlMap map = value.asMap();
  SimulationSpec::Scene scene;
  if (const std::optional<YamlValue> plain = map.optional("plain")) {
    static const std::vector<std::string> kSurfaces = {"floor",      "ceiling",    "walls",      "wall_x_min",
                                                       "wall_x_max", "wall_y_min", "wall_y_max", "obstacles"};
    for (const YamlValue& entry : plain->asSequence()) {
      const std::string name = entry.asString();
      if (std::find(kSurfaces.begin(), kSurfaces.end(), name) == kSurfaces.end()) {
        entry.fail("expected one of floor, ceiling, walls, wall_x_min, wall_x_max, wall_y_min, wall_y_max, obstacles");
      }
      scene.plain.push_back(name);
    }
  }
  if (const std::optional<YamlValue> albedo = map.optional("plain_albedo")) {
    scene.plain_albedo = albedo->asDouble();
    if (!(*scene.plain_albedo >= 0.0 && *scene.plain_albedo <= 1.0)) albedo->fail("expected a reflectance in [0, 1]");
  }
  map.finish();
  return scene;
}

SimulationSpec::Calibration readCalibration(const YamlValue& value) {
  YamlMap map = value.asMap();
  SimulationSpec::Calibration calibration;
  const auto small = [&map](const char* key, double max, const char* unit) -> std::optional<double> {
    const std::optional<YamlValue> entry = map.optional(key);
    if (!entry) return std::nullopt;
    const double v = entry->asDouble();
    if (!(v >= 0.0 && v <= max)) entry->fail(fmt::format("expected a standard deviation in [0, {}] {}", max, unit));
    return v;
  };
  calibration.imu_scale = small("imu_scale", 0.1, "(a fraction)");
  calibration.imu_misalignment = small("imu_misalignment", 0.1, "rad");
  calibration.intrinsics = small("intrinsics", 20.0, "px");
  calibration.extrinsic_rotation = small("extrinsic_rotation", 0.1, "rad");
  calibration.extrinsic_translation = small("extrinsic_translation", 0.05, "m");
  map.finish();
  return calibration;
}

SimulationSpec readSimulation(const YamlValue& value) {
  YamlMap map = value.asMap();
  SimulationSpec simulation;
  if (const auto quadrotor = map.optional("quadrotor")) simulation.quadrotor = readQuadrotor(*quadrotor);
  if (const auto imu = map.optional("imu")) simulation.imu = readImu(*imu);
  if (const auto cameras = map.optional("cameras")) simulation.cameras = readCameras(*cameras);
  if (const auto scene = map.optional("scene")) simulation.scene = readScene(*scene);
  if (const auto calibration = map.optional("calibration")) simulation.calibration = readCalibration(*calibration);
  map.finish();
  return simulation;
}

PlannerSpec readPlanner(const YamlValue& value) {
  YamlMap map = value.asMap();
  PlannerSpec planner;
  if (const std::optional<YamlValue> horizon = map.optional("horizon")) {
    planner.horizon = positive(*horizon);
    if (*planner.horizon > 60.0) horizon->fail("expected a horizon of at most 60 s");
  }
  if (const std::optional<YamlValue> min_horizon = map.optional("min_horizon")) {
    planner.min_horizon = positive(*min_horizon);
    if (*planner.min_horizon > planner.horizon.value_or(3.0)) {
      min_horizon->fail("expected at most planner.horizon (3 s when unset)");
    }
  }
  planner.max_heading_change = optionalPositive(map, "max_heading_change");
  planner.view_fraction = optionalPositive(map, "view_fraction");
  planner.lost_horizon = optionalPositive(map, "lost_horizon");
  map.finish();
  return planner;
}

LoopSpec::Ekf readLoopEkf(const YamlValue& value) {
  YamlMap map = value.asMap();
  LoopSpec::Ekf ekf;
  ekf.q_a = optionalNonNegative(map, "q_a");
  ekf.q_alpha = optionalNonNegative(map, "q_alpha");
  ekf.sigma_px = optionalPositive(map, "sigma_px");
  ekf.sigma_py = optionalPositive(map, "sigma_py");
  ekf.sigma_theta = optionalPositive(map, "sigma_theta");
  if (const std::optional<YamlValue> gate = map.optional("gate_probability")) {
    ekf.gate_probability = gate->asDouble();
    if (!(*ekf.gate_probability > 0.0 && *ekf.gate_probability < 1.0)) gate->fail("expected a probability in (0, 1)");
  }
  map.finish();
  return ekf;
}

LoopSpec::Vio readLoopVio(const YamlValue& value) {
  YamlMap map = value.asMap();
  LoopSpec::Vio vio;
  // A duration in [0, max] s, or in (0, max] s when zero is refused.
  auto seconds = [&map](const char* key, double max, bool zero_allowed, const char* what) -> std::optional<double> {
    const std::optional<YamlValue> entry = map.optional(key);
    if (!entry) return std::nullopt;
    const double s = entry->asDouble();
    if (!(s >= 0.0 && s <= max) || (!zero_allowed && s == 0.0)) {
      entry->fail(fmt::format("expected {} in {}0, {}] s", what, zero_allowed ? "[" : "(", max));
    }
    return s;
  };
  auto count = [&map](const char* key, int min, int max) -> std::optional<int> {
    const std::optional<YamlValue> entry = map.optional(key);
    if (!entry) return std::nullopt;
    const std::int64_t n = entry->asInt64();
    if (n < min || n > max) entry->fail(fmt::format("expected an integer in [{}, {}]", min, max));
    return static_cast<int>(n);
  };
  vio.latency = seconds("latency", 1.0, true, "a latency");
  vio.warmup = seconds("warmup", 10.0, true, "a warm-up");
  if (const std::optional<YamlValue> threaded = map.optional("threaded")) vio.threaded = threaded->asBool();
  vio.imu_noise_inflation = optionalPositive(map, "imu_noise_inflation");
  vio.window_size = count("window_size", 2, 50);
  vio.max_iterations = count("max_iterations", 1, 100);
  vio.max_features = count("max_features", 10, 2000);
  // The ranges one key can be checked against (VioOdometryOptions::isValid checks the rest: the
  // age beyond the latency, the restart within the features kept; 2000 is max_features' bound).
  vio.max_imu_wait = seconds("max_imu_wait", 10.0, true, "a wait");
  vio.max_estimate_age = seconds("max_estimate_age", 10.0, false, "an age");
  vio.min_restart_landmarks = count("min_restart_landmarks", 0, 2000);
  map.finish();
  return vio;
}

double probability(const YamlValue& value) {
  const double p = value.asDouble();
  if (!(p >= 0.0 && p <= 1.0)) value.fail(fmt::format("expected a probability in [0, 1], got {}", p));
  return p;
}

// [[start, end], ...] of mission times, each start < end, in order and not overlapping.
std::vector<TimeWindow> readWindows(const YamlValue& value) {
  std::vector<TimeWindow> windows;
  for (const YamlValue& entry : value.asSequence()) {
    const Eigen::Vector2d window = entry.asVector2();
    if (!(window.x() >= 0.0 && window.y() > window.x())) entry.fail("expected [start, end] with 0 <= start < end, s");
    if (!windows.empty() && window.x() < windows.back().end_s) {
      entry.fail("expected windows in time order, each starting after the previous one ends");
    }
    windows.push_back({window.x(), window.y()});
  }
  return windows;
}

FaultSpec::Camera readCameraFaults(const YamlValue& value) {
  YamlMap map = value.asMap();
  FaultSpec::Camera camera;
  if (const auto drop = map.optional("drop_probability")) camera.drop_probability = probability(*drop);
  if (const auto blackouts = map.optional("blackouts")) camera.blackouts = readWindows(*blackouts);
  map.finish();
  return camera;
}

FaultSpec::Imu readImuFaults(const YamlValue& value) {
  YamlMap map = value.asMap();
  FaultSpec::Imu imu;
  if (const auto gaps = map.optional("gaps")) imu.gaps = readWindows(*gaps);
  if (const auto outliers = map.optional("outlier_probability")) imu.outlier_probability = probability(*outliers);
  map.finish();
  return imu;
}

FaultSpec::Tag readTagFaults(const YamlValue& value) {
  YamlMap map = value.asMap();
  FaultSpec::Tag tag;
  if (const auto ghosts = map.optional("false_detection_rate")) tag.false_detection_rate = probability(*ghosts);
  if (const auto occlusions = map.optional("occlusions")) tag.occlusions = readWindows(*occlusions);
  map.finish();
  return tag;
}

FaultSpec::Vio readVioFaults(const YamlValue& value) {
  YamlMap map = value.asMap();
  FaultSpec::Vio vio;
  if (const auto resets = map.optional("resets")) {
    for (const YamlValue& entry : resets->asSequence()) {
      const double t_s = entry.asDouble();
      if (!(t_s >= 0.0)) entry.fail("expected a mission time of 0 s or more");
      if (!vio.resets.empty() && !(t_s > vio.resets.back())) entry.fail("expected reset times in increasing order");
      vio.resets.push_back(t_s);
    }
  }
  map.finish();
  return vio;
}

FaultSpec::Clock readClockFaults(const YamlValue& value) {
  YamlMap map = value.asMap();
  FaultSpec::Clock clock;
  if (const auto jitter = map.optional("jitter_ms")) {
    clock.jitter_ms = jitter->asDouble();
    // Beyond a camera period (33 ms) the stamps say nothing; the IMU's readings would
    // mostly come out of order.
    if (!(clock.jitter_ms >= 0.0 && clock.jitter_ms <= 30.0)) jitter->fail("expected a jitter in [0, 30] ms");
  }
  map.finish();
  return clock;
}

// Ranges that need more than one key (a control period that is a multiple of the inner
// loop's, hold after lost) are checked by TrackingLoopOptions::isValid when the run starts.
LoopSpec readLoop(const YamlValue& value) {
  YamlMap map = value.asMap();
  LoopSpec loop;
  loop.control_rate = optionalPositive(map, "control_rate");
  loop.inner_loop_rate = optionalPositive(map, "inner_loop_rate");
  loop.replan_rate = optionalPositive(map, "replan_rate");
  loop.prediction_dt = optionalPositive(map, "prediction_dt");
  loop.lost_after = optionalPositive(map, "lost_after");
  loop.hold_after = optionalPositive(map, "hold_after");
  loop.search_after_hold = optionalPositive(map, "search_after_hold");
  loop.sweep_after_hold = optionalNonNegative(map, "sweep_after_hold");
  loop.sweep_speed = optionalPositive(map, "sweep_speed");
  if (const std::optional<YamlValue> rate = map.optional("search_yaw_rate")) loop.search_yaw_rate = rate->asDouble();
  loop.lost_turn_rate_decay = optionalPositive(map, "lost_turn_rate_decay");
  loop.lost_speed_decay = optionalPositive(map, "lost_speed_decay");
  loop.lost_climb = optionalNonNegative(map, "lost_climb");
  if (const std::optional<YamlValue> thrust = map.optional("thrust_range")) {
    const Eigen::Vector2d range = thrust->asVector2();
    if (!(range.x() > 0.0 && range.y() > range.x() && range.y() <= 1.0)) {
      thrust->fail("expected [min, max] fractions of full thrust with 0 < min < max <= 1");
    }
    loop.thrust_range = range;
  }
  loop.truth_position_noise = optionalNonNegative(map, "truth_position_noise");
  loop.truth_heading_noise = optionalNonNegative(map, "truth_heading_noise");
  loop.odometry_turn_after = optionalNonNegative(map, "odometry_turn_after");
  loop.drift_speed = optionalNonNegative(map, "drift_speed");
  loop.drift_acceleration = optionalNonNegative(map, "drift_acceleration");
  loop.max_drift_margin = optionalNonNegative(map, "max_drift_margin");
  if (const auto ekf = map.optional("ekf")) loop.ekf = readLoopEkf(*ekf);
  if (const auto vio = map.optional("vio")) loop.vio = readLoopVio(*vio);
  map.finish();
  return loop;
}

Scenario parseScenarioIn(const std::string& text, const std::string& source, const std::string& folder) {
  YamlMap root = common::parseYamlDocument(text, source);
  Scenario scenario;
  scenario.source = source;
  const YamlValue version = root.required("version");
  if (version.asInt64() != 1) version.fail(fmt::format("this quadtrack reads scenario format 1, got {}", version.asInt64()));
  scenario.name = readName(root.required("name"));
  const YamlValue duration = root.required("duration");
  scenario.duration = positive(duration);
  if (scenario.duration > 1.0e6) duration.fail("more than 10^6 s of simulated time");
  const YamlValue seed = root.required("seed");
  const std::int64_t seed_value = seed.asInt64();
  if (seed_value < 0) seed.fail("expected a seed of 0 or more");
  scenario.seed = static_cast<std::uint64_t>(seed_value);
  scenario.world = readWorld(root.required("world"), folder);
  scenario.uav = readUav(root.required("uav"), scenario.world);
  scenario.target = readTarget(root.required("target"), scenario.world);
  scenario.tracking = readTracking(root.required("tracking"));
  if (const auto planner = root.optional("planner")) scenario.planner = readPlanner(*planner);
  if (const auto loop = root.optional("loop")) scenario.loop = readLoop(*loop);
  if (const auto simulation = root.optional("simulation")) scenario.simulation = readSimulation(*simulation);
  if (const auto faults = root.optional("faults")) scenario.faults = readFaults(*faults);
  root.finish();
  return scenario;
}

}  // namespace

std::optional<int> tagFamilySize(const std::string& family) {
  struct Family {
    const char* name;
    int size;
  };
  // Code counts of the families that apriltag 3 ships (checked against the library by
  // the target tests).
  static constexpr std::array<Family, 9> kFamilies{{{"tag36h11", 587},
                                                    {"tag36h10", 2320},
                                                    {"tag25h9", 35},
                                                    {"tag16h5", 30},
                                                    {"tagCircle21h7", 38},
                                                    {"tagCircle49h12", 65535},
                                                    {"tagStandard41h12", 2115},
                                                    {"tagStandard52h13", 48714},
                                                    {"tagCustom48h12", 42211}}};
  for (const Family& known : kFamilies) {
    if (family == known.name) return known.size;
  }
  return std::nullopt;
}

FaultSpec readFaults(const YamlValue& value) {
  YamlMap map = value.asMap();
  FaultSpec faults;
  if (const auto camera = map.optional("camera")) faults.camera = readCameraFaults(*camera);
  if (const auto imu = map.optional("imu")) faults.imu = readImuFaults(*imu);
  if (const auto tag = map.optional("tag")) faults.tag = readTagFaults(*tag);
  if (const auto vio = map.optional("vio")) faults.vio = readVioFaults(*vio);
  if (const auto clock = map.optional("clock")) faults.clock = readClockFaults(*clock);
  map.finish();
  return faults;
}

FaultSpec loadFaultsFile(const std::string& path) {
  YamlMap root = common::parseYamlDocument(common::readFile(path, common::YamlParseLimits{}.max_bytes), path);
  FaultSpec faults = readFaults(root.required("faults"));
  root.finish();
  return faults;
}

Scenario parseScenario(const std::string& text, const std::string& source) { return parseScenarioIn(text, source, ""); }

Eigen::Vector3d trackingGoal(const Scenario& scenario) {
  const Eigen::Vector2d& last = scenario.target.waypoints.back();
  const double tag_z = scenario.world.bounds.min.z() + scenario.target.height;
  return Eigen::Vector3d(last.x(), last.y(), tag_z) + scenario.tracking.offset;
}

Scenario loadScenarioFile(const std::string& path) {
  const std::string text = common::readFile(path, common::YamlParseLimits{}.max_bytes);
  return parseScenarioIn(text, path, std::filesystem::path(path).parent_path().string());
}

std::vector<std::string> builtinScenarioNames() {
  std::vector<std::string> names;
  for (const BuiltinScenario& builtin : builtinScenarios()) names.emplace_back(builtin.name);
  return names;
}

Scenario loadBuiltinScenario(const std::string& name) {
  for (const BuiltinScenario& builtin : builtinScenarios()) {
    if (name == builtin.name) return parseScenario(std::string(builtin.yaml), "builtin:" + name);
  }
  throw InputError(fmt::format("'{}' is neither a scenario file nor a built-in scenario (built-in: {})", name,
                               fmt::join(builtinScenarioNames(), ", ")));
}

Scenario resolveScenario(const std::string& path_or_name) {
  std::error_code error;
  if (std::filesystem::exists(path_or_name, error)) return loadScenarioFile(path_or_name);
  return loadBuiltinScenario(path_or_name);
}

}  // namespace quadtrack::scenario
