#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "common/input_error.hpp"
#include "common/file_io.hpp"
#include "scenario/scenario.hpp"
#include "scenario/scenario_writer.hpp"

namespace quadtrack::scenario {
namespace {

const std::string kScenarioDir = std::string(QUADTRACK_SOURCE_DIR) + "/scenarios";

std::string paperObstaclesText() {
  return common::readFile(kScenarioDir + "/paper_obstacles.yaml", 1 << 20);
}

std::string errorOf(const std::string& text) {
  try {
    parseScenario(text, "test.yaml");
  } catch (const common::InputError& error) {
    return error.what();
  }
  return "";
}

// The text with the first occurrence of `from` replaced; fails the test if absent.
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

TEST(Scenario, BuiltinsMatchTheFilesAndThePaper) {
  ASSERT_EQ(builtinScenarioNames(), (std::vector<std::string>{"obstacle_course_1ms", "obstacle_course_2ms",
                                                               "obstacle_course_2ms_arcs", "paper_obstacles",
                                                               "paper_open_room"}));
  for (const std::string& name : builtinScenarioNames()) {
    const Scenario builtin = loadBuiltinScenario(name);
    const Scenario file = loadScenarioFile(kScenarioDir + "/" + name + ".yaml");
    EXPECT_EQ(builtin.name, name);
    EXPECT_EQ(builtin.source, "builtin:" + name);
    EXPECT_EQ(file.world.obstacles.size(), builtin.world.obstacles.size());
    // Section V: the UAV starts at (0.1, 0.0, 0.5), the target at (1.5, 0.5), tag at 0.2 m.
    if (name.rfind("paper_", 0) == 0) {
      EXPECT_EQ(builtin.uav.start_position, Eigen::Vector3d(0.1, 0.0, 0.5));
    }
    // The 2 m/s lap starts on its west leg, the UAV right above the UGV.
    if (name == "obstacle_course_2ms") {
      EXPECT_EQ(builtin.uav.start_position.head<2>(), builtin.target.waypoints.front());
    } else {
      EXPECT_EQ(builtin.target.waypoints.front(), Eigen::Vector2d(1.5, 0.5));
    }
    EXPECT_DOUBLE_EQ(builtin.target.height, 0.2);
    // The paper's UGV drove at 0.17 m/s; the obstacle courses are the faster variants of issue 6.
    const double speed = name == "obstacle_course_1ms"                                      ? 1.0
                         : name == "obstacle_course_2ms" || name == "obstacle_course_2ms_arcs" ? 2.0
                                                                                               : 0.17;
    EXPECT_DOUBLE_EQ(builtin.target.speed, speed);
    EXPECT_DOUBLE_EQ(builtin.target.tag.size, 0.218);
    EXPECT_EQ(builtin.target.tag.family, "tag36h11");
  }
  EXPECT_TRUE(loadBuiltinScenario("paper_open_room").world.obstacles.empty());
  EXPECT_EQ(loadBuiltinScenario("paper_obstacles").world.obstacles.size(), 4u);
}

TEST(Scenario, ParsesEveryKey) {
  const Scenario s = parseScenario(paperObstaclesText(), "x.yaml");
  EXPECT_EQ(s.name, "paper_obstacles");
  EXPECT_DOUBLE_EQ(s.duration, 45.0);
  EXPECT_EQ(s.seed, 1u);
  EXPECT_EQ(s.world.bounds.min, Eigen::Vector3d(-1.0, -3.5, 0.0));
  EXPECT_DOUBLE_EQ(s.world.resolution, 0.1);
  EXPECT_DOUBLE_EQ(s.uav.radius, 0.2);
  EXPECT_DOUBLE_EQ(s.uav.max_velocity, 2.0);
  EXPECT_DOUBLE_EQ(s.uav.max_acceleration, 3.0);
  EXPECT_EQ(s.target.waypoints.size(), 4u);
  EXPECT_EQ(s.tracking.offset, Eigen::Vector3d(0.0, 0.0, 0.8));
  EXPECT_DOUBLE_EQ(s.tracking.weight_tracking, 0.1);
  EXPECT_DOUBLE_EQ(s.tracking.weight_length, 0.01);
  EXPECT_FALSE(s.world.pointcloud_path.has_value());
}

struct BadCase {
  const char* from;
  const char* to;
  const char* expected;  // substrings the message must contain, '|'-separated
};

TEST(Scenario, BadValuesNameLineAndKey) {
  const BadCase cases[] = {
      {"version: 1", "version: 2", "test.yaml:8|version|format 1"},
      {"duration: 45.0", "duration: -1", "duration|greater than 0"},
      {"duration: 45.0", "duration: .nan", "duration|finite"},
      {"duration: 45.0", "duration: 1e999", "duration|out of range"},
      {"duration: 45.0", "duration: forty", "duration|expected a number"},
      {"seed: 1", "seed: -4", "seed"},
      {"seed: 1", "seed: 1.5", "seed|whole number"},
      {"name: paper_obstacles", "name: \"a b/c\"", "name"},
      {"max: [10.0, 3.5, 2.5]", "max: [10.0, -4.0, 2.5]", "world.bounds.min|axis y"},
      {"max: [10.0, 3.5, 2.5]", "max: [10.0, 3.5]", "world.bounds.max|3 numbers"},
      {"resolution: 0.1", "resolution: 0", "world.resolution|greater than 0"},
      {"resolution: 0.1", "resolution: 1e-5", "world.resolution|voxels"},
      {"max: [4.3, -0.5, 2.5]", "max: [3.9, -0.5, 2.5]", "world.obstacles[0].min|axis x"},
      {"position: [0.1, 0.0, 0.5]", "position: [20.0, 0.0, 0.5]", "uav.start.position|inside world.bounds"},
      {"position: [0.1, 0.0, 0.5]", "position: [0.1, 0.0, 0.1]", "uav.start.position|radius 0.2 m"},
      {"max: [10.0, 3.5, 2.5]", "max: [1.5e9, 3.5, 2.5]", "world.resolution|voxels"},
      {"position: [0.1, 0.0, 0.5]", "position: [4.1, -1.0, 0.5]", "uav.start.position|inside world.obstacles[0]"},
      {"radius: 0.2", "radius: -0.2", "uav.radius"},
      {"velocity: 2.0", "velocity: 0", "uav.limits.velocity"},
      {"family: tag36h11", "family: tag99h1", "target.tag.family|unknown"},
      {"id: 0", "id: 587", "target.tag.id|0 to 586"},
      {"size: 0.218", "size: 0", "target.tag.size"},
      {"speed: 0.17", "speed: -0.1", "target.path.speed|0 or more"},
      {"waypoints: [[1.5, 0.5], [3.0, 0.0], [6.0, 0.0], [8.0, 0.0]]", "waypoints: []", "target.path.waypoints|at least one"},
      {"[8.0, 0.0]]", "[80.0, 0.0]]", "target.path.waypoints[3]|outside"},
      {"offset: [0.0, 0.0, 0.8]", "offset: [0.0, 0.0]", "tracking.offset"},
      {"length: 0.01", "length: -1", "tracking.weights.length"},
      {"height: 0.2", "height: 0.2\n  colour: red", "unknown key 'target.colour'"},
      {"seed: 1\n", "seed: 1\nextra: 3\n", "test.yaml:12|unknown key 'extra'"},
      {"seed: 1\n", "", "missing required key 'seed'"},
      {"  resolution: 0.1\n", "", "missing required key 'world.resolution'"},
      {"uav:\n", "uav: 3\nx:\n", "uav|expected a mapping"},
  };
  const std::string base = paperObstaclesText();
  for (const BadCase& bad : cases) {
    const std::string message = errorOf(replaced(base, bad.from, bad.to));
    ASSERT_FALSE(message.empty()) << "accepted: " << bad.to;
    std::string expected = bad.expected;
    for (std::size_t start = 0; start <= expected.size();) {
      const std::size_t bar = std::min(expected.find('|', start), expected.size());
      const std::string part = expected.substr(start, bar - start);
      EXPECT_NE(message.find(part), std::string::npos) << "'" << part << "' not in: " << message;
      start = bar + 1;
    }
  }
}

// The optional `loop` section: every key read when present, unset otherwise; bad values
// and unknown keys name their key (and line).
TEST(Scenario, OptionalLoopSection) {
  const Scenario defaults = parseScenario(paperObstaclesText(), "test.yaml");
  EXPECT_FALSE(defaults.loop.control_rate.has_value());
  EXPECT_FALSE(defaults.loop.thrust_range.has_value());
  EXPECT_FALSE(defaults.loop.ekf.q_a.has_value());
  const std::string text = paperObstaclesText() + R"(loop:
  control_rate: 200
  inner_loop_rate: 1000
  replan_rate: 5
  prediction_dt: 0.05
  lost_after: 0.4
  hold_after: 3
  search_after_hold: 6
  search_yaw_rate: -0.5
  lost_climb: 0.4
  thrust_range: [0.2, 0.8]
  truth_position_noise: 0.01
  truth_heading_noise: 0
  ekf: {q_a: 0.2, q_alpha: 0.3, sigma_px: 0.05, sigma_py: 0.06, sigma_theta: 0.1, gate_probability: 0.995}
)";
  const Scenario s = parseScenario(text, "test.yaml");
  EXPECT_EQ(s.loop.control_rate, 200.0);
  EXPECT_EQ(s.loop.inner_loop_rate, 1000.0);
  EXPECT_EQ(s.loop.replan_rate, 5.0);
  EXPECT_EQ(s.loop.prediction_dt, 0.05);
  EXPECT_EQ(s.loop.lost_after, 0.4);
  EXPECT_EQ(s.loop.hold_after, 3.0);
  EXPECT_EQ(s.loop.search_after_hold, 6.0);
  EXPECT_EQ(s.loop.search_yaw_rate, -0.5);
  EXPECT_EQ(s.loop.lost_climb, 0.4);
  EXPECT_NE(errorOf(replaced(text, "lost_climb: 0.4", "lost_climb: -0.1")).find("loop.lost_climb"), std::string::npos);
  ASSERT_TRUE(s.loop.thrust_range.has_value());
  EXPECT_EQ(*s.loop.thrust_range, Eigen::Vector2d(0.2, 0.8));
  EXPECT_EQ(s.loop.truth_position_noise, 0.01);
  EXPECT_EQ(s.loop.truth_heading_noise, 0.0);
  EXPECT_EQ(s.loop.ekf.q_a, 0.2);
  EXPECT_EQ(s.loop.ekf.q_alpha, 0.3);
  EXPECT_EQ(s.loop.ekf.sigma_px, 0.05);
  EXPECT_EQ(s.loop.ekf.sigma_py, 0.06);
  EXPECT_EQ(s.loop.ekf.sigma_theta, 0.1);
  EXPECT_EQ(s.loop.ekf.gate_probability, 0.995);
  EXPECT_NE(errorOf(replaced(text, "control_rate: 200", "control_rate: 0")).find("loop.control_rate"), std::string::npos);
  EXPECT_NE(errorOf(replaced(text, "[0.2, 0.8]", "[0.8, 0.2]")).find("loop.thrust_range"), std::string::npos);
  EXPECT_NE(errorOf(replaced(text, "gate_probability: 0.995", "gate_probability: 1")).find("loop.ekf.gate_probability"),
            std::string::npos);
  EXPECT_NE(errorOf(replaced(text, "sigma_px: 0.05", "sigma_pz: 0.05")).find("loop.ekf.sigma_pz"), std::string::npos);
  const std::string unknown = errorOf(replaced(text, "  replan_rate: 5", "  replan_hz: 5"));
  EXPECT_NE(unknown.find("loop.replan_hz"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("test.yaml:"), std::string::npos) << unknown;
}

// `target.path.laps`: the route unrolled, lap after lap; bad counts name the key.
TEST(Scenario, LapsRepeatTheRoute) {
  const std::string text = paperObstaclesText();
  const Scenario once = parseScenario(text, "test.yaml");
  const std::size_t n = once.target.waypoints.size();
  const std::string with_laps = replaced(text, "    waypoints:", "    laps: 3\n    waypoints:");
  const Scenario thrice = parseScenario(with_laps, "test.yaml");
  ASSERT_EQ(thrice.target.waypoints.size(), 3 * n);
  for (std::size_t k = 0; k < 3 * n; ++k) EXPECT_EQ(thrice.target.waypoints[k], once.target.waypoints[k % n]) << k;
  EXPECT_NE(errorOf(replaced(with_laps, "laps: 3", "laps: 0")).find("target.path.laps"), std::string::npos);
  EXPECT_NE(errorOf(replaced(with_laps, "laps: 3", "laps: 10000000")).find("at most"), std::string::npos);
}

// A lap count whose waypoints would overflow an int64 is refused as too many: laps * the
// route's length was computed in int64 (UBSan in the ASan tree; a count that wrapped to a
// few waypoints passed the check in Release and unrolled until memory ran out).
TEST(Scenario, LapsWhoseWaypointCountOverflowsAreRefused) {
  const std::string with_laps = replaced(paperObstaclesText(), "    waypoints:", "    laps: 3\n    waypoints:");
  for (const char* laps : {"4611686018427387904", "9223372036854775807"}) {
    const std::string error = errorOf(replaced(with_laps, "laps: 3", std::string("laps: ") + laps));
    EXPECT_NE(error.find("target.path.laps"), std::string::npos) << error;
    EXPECT_NE(error.find("at most 1000000 waypoints"), std::string::npos) << error;
  }
}

// The optional `faults` section: every key read, unset ones none, bad values and unknown
// keys named with their line; the same section alone in a `run --faults` file.
TEST(Scenario, OptionalFaultsSection) {
  EXPECT_FALSE(parseScenario(paperObstaclesText(), "test.yaml").faults.any());
  const std::string section = R"(faults:
  camera: {drop_probability: 0.1, blackouts: [[12.0, 13.5], [20, 21]]}
  imu: {gaps: [[20.0, 20.3]], outlier_probability: 0.001}
  tag: {false_detection_rate: 0.05, occlusions: [[5.0, 7.0]]}
  vio: {resets: [15.0, 30]}
  clock: {jitter_ms: 2.0}
)";
  const std::string text = paperObstaclesText() + section;
  const Scenario s = parseScenario(text, "test.yaml");
  ASSERT_TRUE(s.faults.any());
  EXPECT_EQ(s.faults.camera.drop_probability, 0.1);
  EXPECT_EQ(s.faults.camera.blackouts, (std::vector<TimeWindow>{{12.0, 13.5}, {20.0, 21.0}}));
  EXPECT_EQ(s.faults.imu.gaps, (std::vector<TimeWindow>{{20.0, 20.3}}));
  EXPECT_EQ(s.faults.imu.outlier_probability, 0.001);
  EXPECT_EQ(s.faults.tag.false_detection_rate, 0.05);
  EXPECT_EQ(s.faults.tag.occlusions, (std::vector<TimeWindow>{{5.0, 7.0}}));
  EXPECT_EQ(s.faults.vio.resets, (std::vector<double>{15.0, 30.0}));
  EXPECT_EQ(s.faults.clock.jitter_ms, 2.0);
  EXPECT_TRUE(TimeWindow({5.0, 7.0}).contains(5.0));
  EXPECT_FALSE(TimeWindow({5.0, 7.0}).contains(7.0));

  const auto expectError = [&](const std::string& from, const std::string& to, const std::string& key,
                               const std::string& why) {
    const std::string error = errorOf(replaced(text, from, to));
    EXPECT_NE(error.find(key), std::string::npos) << error;
    EXPECT_NE(error.find(why), std::string::npos) << error;
    EXPECT_NE(error.find("test.yaml:"), std::string::npos) << error;
  };
  expectError("drop_probability: 0.1", "drop_probability: 1.5", "faults.camera.drop_probability", "[0, 1]");
  expectError("[[12.0, 13.5], [20, 21]]", "[[12.0, 13.5], [13, 21]]", "faults.camera.blackouts[1]", "time order");
  expectError("[[20.0, 20.3]]", "[[20.3, 20.0]]", "faults.imu.gaps[0]", "start < end");
  expectError("[[5.0, 7.0]]", "[[-1, 7.0]]", "faults.tag.occlusions[0]", "0 <= start");
  expectError("resets: [15.0, 30]", "resets: [15.0, 10]", "faults.vio.resets[1]", "increasing");
  expectError("jitter_ms: 2.0", "jitter_ms: 40", "faults.clock.jitter_ms", "[0, 30] ms");
  expectError("false_detection_rate", "false_detections", "faults.tag.false_detections", "unknown");
  expectError("clock: {", "clocks: {", "faults.clocks", "unknown");

  const std::filesystem::path file = std::filesystem::temp_directory_path() / "quadtrack_test_faults.yaml";
  { std::ofstream(file) << section; }
  EXPECT_EQ(loadFaultsFile(file.string()), s.faults);
  { std::ofstream(file) << section << "seed: 3\n"; }
  try {
    loadFaultsFile(file.string());
    ADD_FAILURE() << "a key beside faults: was accepted";
  } catch (const common::InputError& error) {
    EXPECT_NE(std::string(error.what()).find(file.string()), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find("seed"), std::string::npos) << error.what();
  }
  std::filesystem::remove(file);
}

// The optional `planner` section and `target.path.max_turn_rate` and `max_acceleration`:
// read when present, unset otherwise, and out-of-range values name their key.
TEST(Scenario, OptionalPlannerHorizonAndTurnRate) {
  const Scenario defaults = parseScenario(paperObstaclesText(), "test.yaml");
  EXPECT_FALSE(defaults.planner.horizon.has_value());
  EXPECT_FALSE(defaults.target.max_turn_rate.has_value());
  EXPECT_FALSE(defaults.target.max_acceleration.has_value());
  const std::string text = replaced(paperObstaclesText() + "planner: {horizon: 1.5}\n", "    speed: 0.17",
                                    "    speed: 0.17\n    max_turn_rate: 2.0\n    max_acceleration: 1.5");
  const Scenario s = parseScenario(text, "test.yaml");
  EXPECT_EQ(s.planner.horizon, 1.5);
  EXPECT_EQ(s.target.max_turn_rate, 2.0);
  EXPECT_EQ(s.target.max_acceleration, 1.5);
  EXPECT_NE(errorOf(replaced(text, "max_acceleration: 1.5", "max_acceleration: 0")).find("target.path.max_acceleration"),
            std::string::npos);
  EXPECT_NE(errorOf(replaced(text, "horizon: 1.5", "horizon: 0")).find("planner.horizon"), std::string::npos);
  EXPECT_NE(errorOf(replaced(text, "horizon: 1.5", "horizon: 100")).find("at most 60"), std::string::npos);
  EXPECT_NE(errorOf(replaced(text, "horizon: 1.5", "depth: 1.5")).find("planner.depth"), std::string::npos);
  EXPECT_NE(errorOf(replaced(text, "max_turn_rate: 2.0", "max_turn_rate: -1")).find("target.path.max_turn_rate"),
            std::string::npos);
  EXPECT_EQ(loadBuiltinScenario("obstacle_course_1ms").planner.horizon, 1.0);
}

// The optional `simulation` section: every override is read, unset ones stay unset, and
// bad values and unknown keys name their key and line.
TEST(Scenario, OptionalSimulationOverrides) {
  const std::string text = paperObstaclesText() + R"(simulation:
  quadrotor: {mass: 2.0, inertia: [0.03, 0.03, 0.06], rotor_speed: [50, 1200]}
  imu: {gyroscope_noise_density: 1.0e-4, rate: 400}
  cameras: {rate: 20, noise: 0.0}
)";
  const Scenario s = parseScenario(text, "test.yaml");
  EXPECT_EQ(s.simulation.quadrotor.mass, 2.0);
  EXPECT_EQ(s.simulation.quadrotor.inertia, Eigen::Vector3d(0.03, 0.03, 0.06));
  EXPECT_EQ(s.simulation.quadrotor.rotor_speed, Eigen::Vector2d(50, 1200));
  EXPECT_FALSE(s.simulation.quadrotor.arm_length.has_value());
  EXPECT_EQ(s.simulation.imu.gyroscope_noise_density, 1.0e-4);
  EXPECT_EQ(s.simulation.imu.rate, 400.0);
  EXPECT_FALSE(s.simulation.imu.accelerometer_random_walk.has_value());
  EXPECT_EQ(s.simulation.cameras.rate, 20.0);
  EXPECT_EQ(s.simulation.cameras.noise, 0.0);
  EXPECT_FALSE(parseScenario(paperObstaclesText(), "test.yaml").simulation.quadrotor.mass.has_value());

  EXPECT_NE(errorOf(replaced(text, "mass: 2.0", "mass: -2")).find("simulation.quadrotor.mass"), std::string::npos);
  EXPECT_NE(errorOf(replaced(text, "rotor_speed: [50, 1200]", "rotor_speed: [50, 10]")).find("rotor_speed"), std::string::npos);
  const std::string unknown = errorOf(replaced(text, "rate: 400", "rate: 400, bandwidth: 50"));
  EXPECT_NE(unknown.find("bandwidth"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("test.yaml:"), std::string::npos) << unknown;
  EXPECT_NE(errorOf(replaced(text, "noise: 0.0", "noise: -1")).find("simulation.cameras.noise"), std::string::npos);
}

// The realism knobs of the rig (issue 16, part 3): read, and refused out of range naming the key.
TEST(Scenario, SimulationRealismKnobs) {
  const std::string text = paperObstaclesText() + R"(simulation:
  imu: {vibration_acceleration: 2.6, vibration_angular_rate: 0.2}
  cameras: {exposure: 0.008, gain_variation: 0.04, time_offset: -0.006, time_offset_told: false,
            time_offset_estimated: true, stereo_baseline: 0.1, stereo_resolution: [848, 480]}
  scene: {plain: [floor, wall_x_max], plain_albedo: 0.9}
)";
  const Scenario s = parseScenario(text, "test.yaml");
  EXPECT_EQ(s.simulation.imu.vibration_acceleration, 2.6);
  EXPECT_EQ(s.simulation.imu.vibration_angular_rate, 0.2);
  EXPECT_EQ(s.simulation.cameras.exposure, 0.008);
  EXPECT_EQ(s.simulation.cameras.gain_variation, 0.04);
  EXPECT_EQ(s.simulation.cameras.time_offset, -0.006);
  EXPECT_EQ(s.simulation.cameras.time_offset_told, false);
  EXPECT_EQ(s.simulation.cameras.time_offset_estimated, true);
  EXPECT_EQ(s.simulation.cameras.stereo_baseline, 0.1);
  EXPECT_EQ(s.simulation.cameras.stereo_resolution, Eigen::Vector2d(848, 480));
  EXPECT_EQ(s.simulation.scene.plain, (std::vector<std::string>{"floor", "wall_x_max"}));
  EXPECT_EQ(s.simulation.scene.plain_albedo, 0.9);

  EXPECT_NE(errorOf(replaced(text, "exposure: 0.008", "exposure: 0.05")).find("simulation.cameras.exposure"),
            std::string::npos);
  EXPECT_NE(errorOf(replaced(text, "[848, 480]", "[1280, 720]")).find("simulation.cameras.stereo_resolution"),
            std::string::npos);
  EXPECT_NE(errorOf(replaced(text, "stereo_baseline: 0.1", "stereo_baseline: 0")).find("stereo_baseline"),
            std::string::npos);
  EXPECT_NE(errorOf(replaced(text, "time_offset: -0.006", "time_offset: 0.5")).find("simulation.cameras.time_offset"),
            std::string::npos);
  EXPECT_NE(errorOf(replaced(text, "vibration_acceleration: 2.6", "vibration_acceleration: -1"))
                .find("simulation.imu.vibration_acceleration"),
            std::string::npos);
  const std::string surface = errorOf(replaced(text, "wall_x_max]", "window]"));
  EXPECT_NE(surface.find("simulation.scene.plain"), std::string::npos) << surface;
  EXPECT_NE(surface.find("floor, ceiling, walls"), std::string::npos) << surface;
  EXPECT_NE(errorOf(replaced(text, "plain_albedo: 0.9", "plain_albedo: 1.5")).find("simulation.scene.plain_albedo"),
            std::string::npos);
}

TEST(Scenario, UnknownNamesAndMissingFiles) {
  EXPECT_THROW(loadBuiltinScenario("nope"), common::InputError);
  EXPECT_THROW(resolveScenario("/nonexistent/scenario.yaml"), common::InputError);
  EXPECT_THROW(loadScenarioFile("/nonexistent/scenario.yaml"), common::InputError);
  EXPECT_EQ(resolveScenario("paper_open_room").name, "paper_open_room");
}

TEST(Scenario, PointcloudPathIsRelativeToTheScenarioFile) {
  const std::filesystem::path folder = std::filesystem::temp_directory_path() / "quadtrack_scenario_test";
  std::filesystem::create_directories(folder);
  const std::filesystem::path file = folder / "with_cloud.yaml";
  std::ofstream(file) << replaced(paperObstaclesText(), "  obstacles:\n", "  pointcloud: maps/room.pcd\n  obstacles:\n");
  const Scenario s = loadScenarioFile(file.string());
  ASSERT_TRUE(s.world.pointcloud_path.has_value());
  EXPECT_EQ(*s.world.pointcloud_path, (folder / "maps/room.pcd").string());
  std::filesystem::remove_all(folder);
}

// Whatever the bytes, the loader returns a scenario or throws InputError: nothing else.
TEST(Scenario, FuzzedInputNeverCrashes) {
  const std::string base = paperObstaclesText();
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> byte(0, 255);
  int accepted = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    std::string text = base;
    const int kind = trial % 3;
    if (kind == 0) {  // random bytes
      text.assign(static_cast<std::size_t>(rng() % 400), '\0');
      for (char& c : text) c = static_cast<char>(byte(rng));
    } else if (kind == 1) {  // point mutations of a valid file
      for (int m = 0; m < 1 + static_cast<int>(rng() % 4); ++m) {
        text[rng() % text.size()] = static_cast<char>(" :[]{},-.0123456789e\n#\"'ax"[rng() % 27]);
      }
    } else {  // truncation
      text.resize(rng() % text.size());
    }
    try {
      parseScenario(text, "fuzz.yaml");
      ++accepted;
    } catch (const common::InputError&) {
    }
  }
  // Some point mutations (inside comments) leave a valid file: the fuzzer reached the end.
  EXPECT_GT(accepted, 0);
}


// The version-1 keys of two scenarios, compared exactly.
void expectSameKeys(const Scenario& a, const Scenario& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.duration, b.duration);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.world.bounds.min, b.world.bounds.min);
  EXPECT_EQ(a.world.bounds.max, b.world.bounds.max);
  EXPECT_EQ(a.world.resolution, b.world.resolution);
  ASSERT_EQ(a.world.obstacles.size(), b.world.obstacles.size());
  for (std::size_t i = 0; i < a.world.obstacles.size(); ++i) {
    EXPECT_EQ(a.world.obstacles[i].min, b.world.obstacles[i].min) << i;
    EXPECT_EQ(a.world.obstacles[i].max, b.world.obstacles[i].max) << i;
  }
  EXPECT_EQ(a.uav.start_position, b.uav.start_position);
  EXPECT_EQ(a.uav.start_yaw, b.uav.start_yaw);
  EXPECT_EQ(a.uav.radius, b.uav.radius);
  EXPECT_EQ(a.uav.max_velocity, b.uav.max_velocity);
  EXPECT_EQ(a.uav.max_acceleration, b.uav.max_acceleration);
  EXPECT_EQ(a.target.tag.family, b.target.tag.family);
  EXPECT_EQ(a.target.tag.id, b.target.tag.id);
  EXPECT_EQ(a.target.tag.size, b.target.tag.size);
  EXPECT_EQ(a.target.height, b.target.height);
  EXPECT_EQ(a.target.speed, b.target.speed);
  EXPECT_EQ(a.target.waypoints, b.target.waypoints);
  EXPECT_EQ(a.target.max_turn_rate, b.target.max_turn_rate);
  EXPECT_EQ(a.target.max_acceleration, b.target.max_acceleration);
  EXPECT_EQ(a.planner, b.planner);
  EXPECT_EQ(a.tracking.offset, b.tracking.offset);
  EXPECT_EQ(a.tracking.weight_tracking, b.tracking.weight_tracking);
  EXPECT_EQ(a.tracking.weight_length, b.tracking.weight_length);
}

TEST(ScenarioWriter, EveryBuiltinWithoutOverridesReadsBackExactly) {
  for (const std::string& name : builtinScenarioNames()) {
    Scenario scenario = loadBuiltinScenario(name);
    scenario.loop = {};
    scenario.simulation = {};
    // Values with long decimal forms, which a fixed-precision writer would round.
    scenario.uav.start_yaw = 1.0 / 3.0;
    scenario.target.waypoints.push_back(Eigen::Vector2d(0.1 + 0.2, -2.0 / 7.0));
    scenario.planner.min_horizon = 0.7;
    scenario.planner.view_fraction = 0.9;
    scenario.planner.lost_horizon = 0.9;
    const std::string text = formatScenarioYaml(scenario, "first line\n\nafter a blank one");
    EXPECT_EQ(text.rfind("# first line\n#\n# after a blank one\n", 0), 0U) << text;
    SCOPED_TRACE(name);
    expectSameKeys(parseScenario(text, name + ".yaml"), scenario);
  }
}

TEST(ScenarioWriter, RefusesWhatItDoesNotWrite) {
  Scenario scenario = loadBuiltinScenario("paper_obstacles");
  scenario.loop = {};
  scenario.simulation = {};
  EXPECT_NO_THROW(formatScenarioYaml(scenario));
  Scenario with_loop = scenario;
  with_loop.loop.ekf.q_a = 0.5;
  EXPECT_THROW(formatScenarioYaml(with_loop), std::invalid_argument);
  Scenario with_simulation = scenario;
  with_simulation.simulation.scene.plain = {"floor"};
  EXPECT_THROW(formatScenarioYaml(with_simulation), std::invalid_argument);
  Scenario with_cloud = scenario;
  with_cloud.world.pointcloud_path = "map.pcd";
  EXPECT_THROW(formatScenarioYaml(with_cloud), std::invalid_argument);
  Scenario with_faults = scenario;
  with_faults.faults.vio.resets = {3.0};
  EXPECT_THROW(formatScenarioYaml(with_faults), std::invalid_argument);
}

}  // namespace
}  // namespace quadtrack::scenario
